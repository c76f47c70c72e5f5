// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Canonical form and order of a float: mag is the magnitude with zeros and
// flushed subnormals as 0, neg says the value is below zero (a negative zero is
// not), so that (neg, mag) orders non-NaN values as floats (tni_fpc_order).
module tni_fpc_key #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    input  wire [EXP_W+MAN_W:0]   x,
    output wire [EXP_W+MAN_W:0]   canon,
    output wire                   nan,
    output wire                   neg,
    output wire [EXP_W+MAN_W-1:0] mag
);

localparam W = EXP_W + MAN_W + 1;

wire [EXP_W-1:0] e = x[W-2:MAN_W];
wire [MAN_W-1:0] f = x[MAN_W-1:0];
wire             zero = e == 0;
assign nan   = (&e) && f != 0;
assign canon = nan  ? {1'b0, {EXP_W{1'b1}}, 1'b1, {(MAN_W-1){1'b0}}} :
               zero ? {x[W-1], {(W-1){1'b0}}} : x;
assign mag = zero ? {(W-1){1'b0}} : x[W-2:0];
assign neg = x[W-1] && !zero;

endmodule

`resetall
