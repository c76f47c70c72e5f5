// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point compare and minNum/maxNum, combinational.  Subnormal encodings
// read as zero (DAZ) and -0 == +0; comparisons with NaN are false; min/max
// ignore a NaN operand and return the first operand on equality.  Outputs are
// canonical (flushed zeros, canonical NaN).  Bit-exact with model/fp.py.
// (tni_fpc_sel and tni_fpc_le are its single-output forms; this one computes the
// two order keys once for all four outputs.)
module tni_fpc_cmp #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    input  wire [EXP_W+MAN_W:0] a,
    input  wire [EXP_W+MAN_W:0] b,
    output wire                 lt,     // a < b
    output wire                 le,     // a <= b
    output wire [EXP_W+MAN_W:0] min_ab,
    output wire [EXP_W+MAN_W:0] max_ab
);

localparam W = EXP_W + MAN_W + 1;

wire [W-1:0] ca, cb;
wire         a_nan, b_nan, o_lt, o_eq;
tni_fpc_order #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ord (.a(a), .b(b), .lt(o_lt), .eq(o_eq),
    .a_nan(a_nan), .b_nan(b_nan), .ca(ca), .cb(cb));

assign lt = !a_nan && !b_nan && o_lt;
assign le = !a_nan && !b_nan && (o_lt || o_eq);
assign min_ab = (a_nan || (!b_nan && !o_lt && !o_eq)) ? cb : ca;
assign max_ab = (a_nan || (!b_nan && o_lt)) ? cb : ca;

endmodule

`resetall
