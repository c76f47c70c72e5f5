// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Canonical form and order key of a float: key = +magnitude for sign 0 and
// -magnitude for sign 1 (zeros and flushed subnormals are 0), so that signed
// integer order is float order for non-NaN values.
module tni_fpc_key #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    input  wire [EXP_W+MAN_W:0] x,
    output wire [EXP_W+MAN_W:0] canon,
    output wire                 nan,
    output wire signed [EXP_W+MAN_W+1:0] key
);

localparam W = EXP_W + MAN_W + 1;

wire [EXP_W-1:0] e = x[W-2:MAN_W];
wire [MAN_W-1:0] f = x[MAN_W-1:0];
wire             zero = e == 0;
assign nan   = (&e) && f != 0;
assign canon = nan  ? {1'b0, {EXP_W{1'b1}}, 1'b1, {(MAN_W-1){1'b0}}} :
               zero ? {x[W-1], {(W-1){1'b0}}} : x;
wire [W:0] mag = {2'b00, zero ? {(W-1){1'b0}} : x[W-2:0]};
assign key = x[W-1] ? -$signed(mag) : $signed(mag);

endmodule

`resetall
