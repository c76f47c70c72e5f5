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

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// Both streams keep the valid/ready rule.  Proven alone (F_TOP_TNI_STAGE, tb/formal):
// with the input's beats numbered, every beat leaves once and in order.
`ifdef F_TOP_TNI_STAGE
localparam F_TOP = 1;
`else
localparam F_TOP = 0;
`endif
/* verilator lint_off UNUSEDSIGNAL */
wire f_reset_done;   // a reset was seen: the state is defined (read by the proof's part)
/* verilator lint_on UNUSEDSIGNAL */
tni_f_pass #(.WIDTH(WIDTH), .PROOF(F_TOP)) f_io (
    .clk(clk), .rst(rst), .s_data(s_data), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_data), .m_valid(m_valid), .m_ready(m_ready), .done(f_reset_done));
`ifdef F_TOP_TNI_STAGE
wire [WIDTH-1:0] f_in, f_out;    // beats in and out: the input's beat k carries k
tni_f_beats #(.WIDTH(WIDTH)) f_bi (.clk(clk), .rst(rst), .valid(s_valid), .ready(s_ready), .n(f_in));
tni_f_beats #(.WIDTH(WIDTH)) f_bo (.clk(clk), .rst(rst), .valid(m_valid), .ready(m_ready), .n(f_out));
always @* begin
    if (s_valid) assume (s_data == f_in);
    if (f_reset_done && !rst) begin
        assert (f_in - f_out == {{(WIDTH-1){1'b0}}, valid_q});
        if (valid_q) assert (data_q == f_out);
        cover (f_out == 2 && valid_q && !m_ready && s_valid);   // held, with the next beat waiting
    end
end
`endif
`endif

endmodule

`resetall
