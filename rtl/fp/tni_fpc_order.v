// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The order of two floats, combinational: lt (a < b) and eq (a == b) as if
// neither were NaN (-0 == +0, subnormal encodings read as zero), with the NaN
// flags and canonical forms beside them for the compare and min/max forms
// (tni_fpc_le, tni_fpc_sel, tni_fpc_cmp).  On sign and magnitude: one magnitude
// compare and a select, no negation.
module tni_fpc_order #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    input  wire [EXP_W+MAN_W:0] a,
    input  wire [EXP_W+MAN_W:0] b,
    output wire                 lt,
    output wire                 eq,
    output wire                 a_nan,
    output wire                 b_nan,
    output wire [EXP_W+MAN_W:0] ca,
    output wire [EXP_W+MAN_W:0] cb
);

localparam W = EXP_W + MAN_W + 1;

wire             na, nb;
/* verilator lint_off UNUSEDSIGNAL */
wire [W-2:0]     ma, mb;   // the raw magnitudes order the same (below)
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_key #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ka (.x(a), .canon(ca), .nan(a_nan), .neg(na), .mag(ma));
tni_fpc_key #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_kb (.x(b), .canon(cb), .nan(b_nan), .neg(nb), .mag(mb));

// The raw magnitudes order as the flushed ones except between two zeros or
// subnormals, which are all equal: the compare starts at the inputs, beside the
// zero tests rather than after them.
wire za = a[W-2:MAN_W] == 0;
wire zb = b[W-2:MAN_W] == 0;
wire m_lt = !(za && zb) && a[W-2:0] < b[W-2:0];
wire m_eq = (za && zb) || a[W-2:0] == b[W-2:0];
// below zero the larger magnitude is the smaller value
assign lt = na != nb ? na : (na ? !m_lt && !m_eq : m_lt);
assign eq = na == nb && m_eq;

endmodule

`resetall
