// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The rounding stage the FP cores share (tni_fpc_add, tni_fpc_mul), combinational:
// the kept P bits of a normalised result plus its round and sticky bits, rounded
// by rm (tni_bus.vh RM_*, model/fp.py), and what an overflow becomes in that
// mode.  The rules of docs/numerics.md.
module tni_fpc_round #(
    parameter P = 24    // kept bits: the significand with its leading one
) (
    input  wire [1:0]   rm,
    input  wire         sign,
    input  wire [P-1:0] kept,
    input  wire         rbit,      // first bit below kept
    input  wire         sbit,      // OR of all bits below rbit
    output wire [P:0]   rounded,   // kept + the increment; bit P: a carry out
    output wire         ovf_max,   // an overflow rounds to the largest finite value, not inf
    output wire         neg_zero   // an exact zero sum is -0 in this mode (RDN)
);

localparam W = 32;   // (only for the include's record helper)
`include "tni_layout.vh"
`include "tni_bus.vh"

reg inc;
always @* begin
    case (rm)
        RM_RNE:  inc = rbit && (sbit || kept[0]);
        RM_RDN:  inc = sign && (rbit || sbit);
        RM_RUP:  inc = !sign && (rbit || sbit);
        default: inc = 1'b0;   // RM_RTZ
    endcase
end

assign rounded  = {1'b0, kept} + {{P{1'b0}}, inc};
assign ovf_max  = rm == RM_RTZ || (rm == RM_RDN && !sign) || (rm == RM_RUP && sign);
assign neg_zero = rm == RM_RDN;

endmodule

`resetall
