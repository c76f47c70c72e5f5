// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// a <= b and a < b for floats, combinational; false when either is NaN; -0 == +0
// and subnormal encodings read as zero.
module tni_fpc_le #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    input  wire [EXP_W+MAN_W:0] a,
    input  wire [EXP_W+MAN_W:0] b,
    output wire                 le,
    output wire                 lt
);

localparam W = EXP_W + MAN_W + 1;

/* verilator lint_off UNUSEDSIGNAL */
wire [W-1:0] ca, cb;   // canonical forms are not needed for a comparison
/* verilator lint_on UNUSEDSIGNAL */
wire         a_nan, b_nan, o_lt, o_eq;
tni_fpc_order #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ord (.a(a), .b(b), .lt(o_lt), .eq(o_eq),
    .a_nan(a_nan), .b_nan(b_nan), .ca(ca), .cb(cb));

assign le = !a_nan && !b_nan && (o_lt || o_eq);
assign lt = !a_nan && !b_nan && o_lt;

endmodule

`resetall
