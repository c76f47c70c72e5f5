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
tni_stream_prop #(.WIDTH(WIDTH), .ASSUME(F_TOP ? 1 : 2)) f_s (
    .clk(clk), .rst(rst), .data(s_data), .valid(s_valid), .ready(s_ready));
tni_stream_prop #(.WIDTH(WIDTH)) f_m (
    .clk(clk), .rst(rst), .data(m_data), .valid(m_valid), .ready(m_ready));
`ifdef F_TOP_TNI_STAGE
reg             f_past_valid, f_reset_done;
reg [WIDTH-1:0] f_in, f_out;   // beats in and out: the input's beat k carries k
initial begin
    f_past_valid = 1'b0;
    f_reset_done = 1'b0;
    f_in         = 0;
    f_out        = 0;
end
always @(posedge clk) begin
    f_past_valid <= 1'b1;
    if (s_valid && s_ready) f_in  <= f_in + 1'b1;
    if (m_valid && m_ready) f_out <= f_out + 1'b1;
    if (rst) begin
        f_reset_done <= 1'b1;
        f_in         <= 0;
        f_out        <= 0;
    end
end
always @* begin
    if (!f_past_valid) assume (rst);
    else assert (f_reset_done);   // reset came first: every later state is a defined one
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
