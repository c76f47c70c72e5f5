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
wire         a_nan, b_nan;
wire signed [W:0] ka, kb;

tni_fpc_key #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ka (.x(a), .canon(ca), .nan(a_nan), .key(ka));
tni_fpc_key #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_kb (.x(b), .canon(cb), .nan(b_nan), .key(kb));

wire b_wins = IS_MAX ? (kb > ka) : (kb < ka);
assign y = (a_nan || (!b_nan && b_wins)) ? cb : ca;

endmodule

`resetall
