// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The valid/ready rule on one stream as a property: once valid is high and
// ready low at an edge, valid and data hold at the next one (a reset cycle
// excepted).  Only under `TNI_CHECKS, which the formal flow (tb/formal) and
// the benches' simulator builds define; synthesis sees an empty module.
//
// ASSUME = 0 asserts the rule (a block's output stream, and a nested block's
// input: the stream a neighbour drives); ASSUME = 1 assumes it (a block's input
// stream, where that block is the top of a proof: its environment's promise).
module tni_stream_prop #(
    parameter WIDTH  = 32,
    /* verilator lint_off UNUSEDPARAM */
    parameter ASSUME = 0   // used under `TNI_CHECKS only
    /* verilator lint_on UNUSEDPARAM */
) (
    input wire             clk,
    input wire             rst,
    input wire [WIDTH-1:0] data,
    input wire             valid,
    input wire             ready
);

`ifdef TNI_CHECKS
reg             waiting;   // valid and not ready at the last edge, out of reset
reg [WIDTH-1:0] last;

initial waiting = 1'b0;

always @(posedge clk) begin
    waiting <= valid && !ready && !rst;
    last    <= data;
end

wire held = !waiting || rst || (valid && data == last);

generate
if (ASSUME == 1) begin : g_assume
    always @* assume (held);
end else begin : g_assert
    always @* assert (held);
end
endgenerate
`else
/* verilator lint_off UNUSEDSIGNAL */
wire unused = &{1'b0, clk, rst, data, valid, ready};
/* verilator lint_on UNUSEDSIGNAL */
`endif

endmodule

`resetall
