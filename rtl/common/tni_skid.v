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

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// In every Verilator bench and in the formal flow (tb/formal): both streams
// keep the valid/ready rule; a beat is parked only behind a stalled output
// and s_ready is low while one is.  Proven alone (F_TOP_TNI_SKID): with the
// input's beats numbered, every beat leaves once, in order, whatever the
// stalls on either side.
`ifdef F_TOP_TNI_SKID
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
wire f_reset_done;   // a reset was seen: the state is defined
tni_f_pass #(.WIDTH(WIDTH), .PROOF(F_TOP)) f_io (
    .clk(clk), .rst(rst), .s_data(s_data), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_data), .m_valid(m_valid), .m_ready(m_ready), .done(f_reset_done));
always @*
    if (f_reset_done && !rst) begin
        assert (!tmp_valid_reg || m_valid_reg);
        assert (!(tmp_valid_reg && s_ready_reg));
    end
`ifdef F_TOP_TNI_SKID
wire [WIDTH-1:0] f_in, f_out;   // beats in and out: the input's beat k carries k
tni_f_beats #(.WIDTH(WIDTH)) f_bi (.clk(clk), .rst(rst), .valid(s_valid), .ready(s_ready), .n(f_in));
tni_f_beats #(.WIDTH(WIDTH)) f_bo (.clk(clk), .rst(rst), .valid(m_valid), .ready(m_ready), .n(f_out));
always @* begin
    if (s_valid) assume (s_data == f_in);
    if (f_reset_done && !rst) begin
        assert (f_in - f_out == {{(WIDTH-1){1'b0}}, m_valid_reg} + {{(WIDTH-1){1'b0}}, tmp_valid_reg});
        if (m_valid_reg) assert (m_data_reg == f_out);
        if (tmp_valid_reg) assert (tmp_data_reg == f_out + 1'b1);
        cover (tmp_valid_reg && m_ready);                     // parked, then drained
        cover (f_out == 3 && s_valid && s_ready && m_ready);  // beats in and out together
    end
end
`endif
`endif

endmodule

`resetall
