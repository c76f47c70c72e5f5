// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// maxNum (IS_MAX = 1) or minNum (IS_MAX = 0) of two floats, combinational: a NaN
// operand is ignored, equality returns a, the output is canonical.  The
// single-output form of tni_fpc_cmp, for datapaths.
module tni_fpc_sel #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter IS_MAX = 1    // 1: maxNum, 0: minNum
) (
    input  wire [EXP_W+MAN_W:0] a,
    input  wire [EXP_W+MAN_W:0] b,
    output wire [EXP_W+MAN_W:0] y
);

localparam W = EXP_W + MAN_W + 1;

wire [W-1:0] ca, cb;
wire         a_nan, b_nan, lt, eq;
tni_fpc_order #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ord (.a(a), .b(b), .lt(lt), .eq(eq),
    .a_nan(a_nan), .b_nan(b_nan), .ca(ca), .cb(cb));

wire b_wins = IS_MAX ? lt : !lt && !eq;
assign y = (a_nan || (!b_nan && b_wins)) ? cb : ca;

endmodule

`resetall
