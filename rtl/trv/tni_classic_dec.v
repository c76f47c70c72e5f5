// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// A classic BVH node record (model/layout.py CLASSIC_NODE, tni_layout.vh)
// decoded, combinational: the box (W-bit floats in the low bits of their words),
// the left child or first primitive, the primitive count (0: inner) and the
// parent (TNI_NULL at the root).  Both single-pipeline steps read their nodes so.
module tni_classic_dec #(
    parameter W         = 32,    // float bits of the box format
    parameter NODE_BITS = 256    // the record as the node L1 delivers it
) (
    input  wire [NODE_BITS-1:0] rec,
    output wire [3*W-1:0]       bmin,   // {z, y, x}
    output wire [3*W-1:0]       bmax,
    output wire [31:0]          child,
    output wire [7:0]           count,
    output wire [31:0]          par
);

`include "tni_layout.vh"

// the record is an argument: a continuous assignment follows its function's
// arguments only (Icarus does not see a module signal read inside)
function [W-1:0] f;   // float field of word i
    input [NODE_BITS-1:0] d;
    input integer i;
    f = d[32 * i +: W];
endfunction

assign bmin  = {f(rec, TNI_CLASSIC_NODE_BOX_MIN_Z_W), f(rec, TNI_CLASSIC_NODE_BOX_MIN_Y_W),
                f(rec, TNI_CLASSIC_NODE_BOX_MIN_X_W)};
assign bmax  = {f(rec, TNI_CLASSIC_NODE_BOX_MAX_Z_W), f(rec, TNI_CLASSIC_NODE_BOX_MAX_Y_W),
                f(rec, TNI_CLASSIC_NODE_BOX_MAX_X_W)};
assign child = rec[32 * TNI_CLASSIC_NODE_CHILD_W +: 32];
assign count = rec[32 * TNI_CLASSIC_NODE_COUNT_W + TNI_CLASSIC_NODE_COUNT_LSB +: TNI_CLASSIC_NODE_COUNT_BITS];
wire [23:0] par24 = rec[32 * TNI_CLASSIC_NODE_PARENT_W + TNI_CLASSIC_NODE_PARENT_LSB +: TNI_CLASSIC_NODE_PARENT_BITS];
assign par = &par24 ? TNI_NULL : {8'd0, par24};

// a record holds all of its words, whatever the box format uses of them
/* verilator lint_off UNUSEDSIGNAL */
wire unused_rec = &{1'b0, rec};
/* verilator lint_on UNUSEDSIGNAL */

endmodule

`resetall
