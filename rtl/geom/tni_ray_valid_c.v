// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Ray validity, combinational (ROBUSTNESS B9): origin and direction finite,
// direction not the zero vector, tmin finite, tmax not NaN (+inf allowed),
// tmin <= tmax.  Bit-exact with model/geometry.py ray_valid().
module tni_ray_valid_c #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
) (
    // only the exponent fields of origin and direction matter here
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [3*(EXP_W+MAN_W+1)-1:0] org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] dir,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [EXP_W+MAN_W:0]         tmin,
    input  wire [EXP_W+MAN_W:0]         tmax,
    output wire                         ok
);

localparam W = EXP_W + MAN_W + 1;

// exponent fields of the ray's components
wire [EXP_W-1:0] eo0 = org[MAN_W +: EXP_W], eo1 = org[W + MAN_W +: EXP_W], eo2 = org[2*W + MAN_W +: EXP_W];
wire [EXP_W-1:0] ed0 = dir[MAN_W +: EXP_W], ed1 = dir[W + MAN_W +: EXP_W], ed2 = dir[2*W + MAN_W +: EXP_W];
wire [EXP_W-1:0] etn = tmin[MAN_W +: EXP_W];

wire tmax_nan = (&tmax[W-2:MAN_W]) && (tmax[MAN_W-1:0] != 0);
wire ordered;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_le (.a(tmin), .b(tmax), .le(ordered), .lt(unused_lt));

// finite: exponent not all ones; nonzero: exponent not 0 (subnormals read as zero)
assign ok = !(&eo0) && !(&eo1) && !(&eo2) && !(&ed0) && !(&ed1) && !(&ed2)
       && ((|ed0) || (|ed1) || (|ed2)) && !(&etn) && !tmax_nan && ordered;

endmodule

`resetall
