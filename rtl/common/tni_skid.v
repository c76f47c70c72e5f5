// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Skid buffer: a valid/ready register slice with a registered s_ready.
// Full throughput; nothing is lost or duplicated under any stall pattern.
module tni_skid #(
    parameter WIDTH = 32  // payload bits
) (
    input  wire             clk,
    input  wire             rst,
    input  wire [WIDTH-1:0] s_data,
    input  wire             s_valid,
    output wire             s_ready,
    output wire [WIDTH-1:0] m_data,
    output wire             m_valid,
    input  wire             m_ready
);

reg [WIDTH-1:0] m_data_reg, m_data_next;
reg             m_valid_reg, m_valid_next;
reg [WIDTH-1:0] tmp_data_reg, tmp_data_next;
reg             tmp_valid_reg, tmp_valid_next;
reg             s_ready_reg, s_ready_next;

assign s_ready = s_ready_reg;
assign m_data  = m_data_reg;
assign m_valid = m_valid_reg;

always @* begin
    m_data_next    = m_data_reg;
    m_valid_next   = m_valid_reg;
    tmp_data_next  = tmp_data_reg;
    tmp_valid_next = tmp_valid_reg;
    if (s_ready_reg) begin
        if (m_ready || !m_valid_reg) begin
            m_data_next  = s_data;
            m_valid_next = s_valid;
        end else if (s_valid) begin
            // output stalled: park the beat in the skid register
            tmp_data_next  = s_data;
            tmp_valid_next = 1'b1;
        end
    end else if (m_ready) begin
        m_data_next    = tmp_data_reg;
        m_valid_next   = tmp_valid_reg;
        tmp_valid_next = 1'b0;
    end
    s_ready_next = !tmp_valid_next;
end

always @(posedge clk) begin
    m_data_reg    <= m_data_next;
    tmp_data_reg  <= tmp_data_next;
    m_valid_reg   <= m_valid_next;
    tmp_valid_reg <= tmp_valid_next;
    s_ready_reg   <= s_ready_next;
    if (rst) begin
        m_valid_reg   <= 1'b0;
        tmp_valid_reg <= 1'b0;
        s_ready_reg   <= 1'b0;
    end
end

endmodule

`resetall
