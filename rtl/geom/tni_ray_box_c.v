// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Ray-box slab test, combinational (docs/numerics.md "Ray-box").  Near and far
// planes come from the sign bit of inv; t = (s*b - s*o) * |inv| with s = -1 for a
// negative inv, so the near datapath rounds down and the far one up (DIRECTED)
// whatever the direction.  A NaN plane (0 * inf) does not constrain (minNum/
// maxNum).  The interval then widens by BOX_ULPS ulps at each end.
// Vectors are packed x | y << W | z << 2W.
module tni_ray_box_c #(
    parameter EXP_W    = 8,   // exponent bits
    parameter MAN_W    = 23,  // fraction bits
    parameter DIRECTED = 1,   // 1: entry rounds down, exit up; 0: both RNE
    parameter BOX_ULPS = 2    // widening of [entry, exit], ulps at each end
) (
    input  wire [3*(EXP_W+MAN_W+1)-1:0] org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] inv,
    input  wire [EXP_W+MAN_W:0]         tmin,
    input  wire [EXP_W+MAN_W:0]         tmax,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] bmin,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] bmax,
    output wire                         hit,
    output wire [EXP_W+MAN_W:0]         entry
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_layout.vh"
`include "tni_bus.vh"   // RM_* rounding modes
localparam [1:0] RM_NEAR = DIRECTED ? RM_RDN : RM_RNE;
localparam [1:0] RM_FAR  = DIRECTED ? RM_RUP : RM_RNE;

wire [W-1:0] t_near [0:2];
wire [W-1:0] t_far  [0:2];

genvar i;
generate
for (i = 0; i < 3; i = i + 1) begin : g_axis
    wire [W-1:0] o  = org[i*W +: W];
    wire [W-1:0] iv = inv[i*W +: W];
    wire         neg = iv[W-1];
    wire [W-1:0] lo = bmin[i*W +: W];
    wire [W-1:0] hi = bmax[i*W +: W];
    wire [W-1:0] nb = neg ? hi : lo;
    wire [W-1:0] fb = neg ? lo : hi;
    // sign flips are exact: s*b, s*o
    wire [W-1:0] nb_s = {nb[W-1] ^ neg, nb[W-2:0]};
    wire [W-1:0] fb_s = {fb[W-1] ^ neg, fb[W-2:0]};
    wire [W-1:0] o_s  = {o[W-1] ^ neg, o[W-2:0]};
    wire [W-1:0] ainv = {1'b0, iv[W-2:0]};
    wire [W-1:0] a_near, a_far;
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sub_n (.a(nb_s), .b(o_s), .sub(1'b1), .rm(RM_NEAR), .y(a_near));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sub_f (.a(fb_s), .b(o_s), .sub(1'b1), .rm(RM_FAR),  .y(a_far));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_mul_n (.a(a_near), .b(ainv), .rm(RM_NEAR), .y(t_near[i]));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_mul_f (.a(a_far),  .b(ainv), .rm(RM_FAR),  .y(t_far[i]));
end
endgenerate

// entry = max(max(nx, ny), max(nz, tmin)); exit = min(min(fx, fy), min(fz, tmax))
wire [W-1:0] n01, n2m, f01, f2m, entry_raw, exit_raw, entry_w, exit_w;
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(1)) u_n01 (.a(t_near[0]), .b(t_near[1]), .y(n01));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(1)) u_n2m (.a(t_near[2]), .b(tmin), .y(n2m));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(1)) u_nen (.a(n01), .b(n2m), .y(entry_raw));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(0)) u_f01 (.a(t_far[0]), .b(t_far[1]), .y(f01));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(0)) u_f2m (.a(t_far[2]), .b(tmax), .y(f2m));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(0)) u_fex (.a(f01), .b(f2m), .y(exit_raw));

generate
if (BOX_ULPS != 0) begin : g_widen
    tni_fpc_step #(.EXP_W(EXP_W), .MAN_W(MAN_W), .K(-BOX_ULPS)) u_down (.x(entry_raw), .y(entry_w));
    tni_fpc_step #(.EXP_W(EXP_W), .MAN_W(MAN_W), .K(BOX_ULPS))  u_up   (.x(exit_raw),  .y(exit_w));
end else begin : g_exact
    assign entry_w = entry_raw;
    assign exit_w  = exit_raw;
end
endgenerate

/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_hit (.a(entry_w), .b(exit_w), .le(hit), .lt(unused_lt));
assign entry = entry_w;

endmodule

`resetall
