// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// One register stage of a stream: m_data and m_valid are registers, s_ready is
// combinational (!m_valid || m_ready), so a stage costs WIDTH flip-flops where
// a skid buffer (tni_skid) costs twice that.  Use it where the logic behind
// m_ready is short and the point is to start the next stage from registers.
module tni_stage #(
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

reg [WIDTH-1:0] data_q;
reg             valid_q;

assign s_ready = !valid_q || m_ready;
assign m_data  = data_q;
assign m_valid = valid_q;

always @(posedge clk) begin
    if (s_ready) begin
        valid_q <= s_valid;
        if (s_valid) data_q <= s_data;
    end
    if (rst) valid_q <= 1'b0;
end

endmodule

`resetall
