// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Ray-box slab test (docs/numerics.md "Ray-box").  The min planes subtract
// org_min and the max planes org_max: the same origin in one format; with a box
// format narrower than the ray's, its origin rounded up and down, so that every
// plane's distance errs outward (model/rays.py make_rays).  Near and far
// planes come from the sign bit of inv; t = (s*b - s*o) * |inv| with s = -1 for a
// negative inv, so the near datapath rounds down and the far one up (DIRECTED)
// whatever the direction.  A NaN plane (0 * inf) does not constrain (minNum/
// maxNum).  The interval then widens by BOX_ULPS ulps at each end.
// Vectors are packed x | y << W | z << 2W.  CUTS (tni_stages.vh) places pipeline
// registers, advanced by en, at up to six cut points; hit and entry follow the
// inputs by tni_ncuts(CUTS) cycles (0: combinational, clk and en unused).
module tni_ray_box_c #(
    parameter EXP_W    = 8,   // exponent bits
    parameter MAN_W    = 23,  // fraction bits
    parameter DIRECTED = 1,   // 1: entry rounds down, exit up; 0: both RNE
    parameter BOX_ULPS = 2,   // widening of [entry, exit], ulps at each end
    parameter [5:0] CUTS = 6'b000000  // pipeline registers at the cut points (tni_stages.vh)
) (
    input  wire                         clk,
    input  wire                         en,       // the pipeline advances
    input  wire [3*(EXP_W+MAN_W+1)-1:0] org_min,  // the origin the min planes subtract
    input  wire [3*(EXP_W+MAN_W+1)-1:0] org_max,  // the origin the max planes subtract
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
`include "tni_stages.vh"
// cycles from the inputs to the multiplies and to the min/max tree
localparam integer L_MUL = tni_ncuts({30'd0, CUTS[1:0]});
localparam integer L_SEL = tni_ncuts({28'd0, CUTS[3:0]});

// tmin and tmax meet the planes at the min/max tree
wire [W-1:0] tmin_s, tmax_s;
tni_preg #(.WIDTH(2 * W), .ON(L_SEL != 0), .N(L_SEL)) u_dt (.clk(clk), .en(en),
    .d({tmin, tmax}), .q({tmin_s, tmax_s}));

wire [W-1:0] t_near [0:2];
wire [W-1:0] t_far  [0:2];

// Neither the subtracts nor the multiplies wait for the plane choice: with s = -1
// for a negative inv, RDN(s*x) = s*RUP(x) (and RNE is symmetric), so
//   near = RDN(RDN(s*nb - s*o) * |inv|) = s * RUP(RUP(hi - o) * |inv|) for s = -1,
// and both planes' products are always P_lo = RDN(RDN(lo - o) * |inv|) and
// P_hi = RUP(RUP(hi - o) * |inv|); the choice and the sign flip come after them:
//   t_near = neg ? -P_hi : P_lo,  t_far = neg ? -P_lo : P_hi.
// (A NaN product may come out with its sign set; the min/max tree ignores NaN
// operands either way.)
genvar i;
generate
for (i = 0; i < 3; i = i + 1) begin : g_axis
    wire [W-1:0] o_lo = org_min[i*W +: W];
    wire [W-1:0] o_hi = org_max[i*W +: W];
    wire [W-1:0] iv = inv[i*W +: W];
    wire [W-1:0] lo = bmin[i*W +: W];
    wire [W-1:0] hi = bmax[i*W +: W];
    wire [W-2:0] ainv_w, ainv_lo, ainv_hi;   // |inv|, its sign bit 0
    wire [W-1:0] d_lo, d_hi, d_lo_c, d_hi_c, p_lo, p_hi, p_lo_c, p_hi_c;
    wire         neg_s;
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_sub_lo (.clk(clk), .en(en), .a(lo), .b(o_lo), .sub(1'b1), .rm(RM_NEAR), .y(d_lo));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_sub_hi (.clk(clk), .en(en), .a(hi), .b(o_hi), .sub(1'b1), .rm(RM_FAR),  .y(d_hi));
    tni_preg #(.WIDTH(2 * W), .ON(CUTS[1])) u_c1 (.clk(clk), .en(en), .d({d_lo, d_hi}), .q({d_lo_c, d_hi_c}));
    // |inv| waits L_MUL stages; its last register is one per multiplier (KEEP):
    // one copy would drive the partial products of both (of four in a dual unit)
    tni_preg #(.WIDTH(W - 1), .ON(L_MUL > 1), .N(L_MUL - 1)) u_dinv (.clk(clk), .en(en), .d(iv[W-2:0]), .q(ainv_w));
    tni_preg #(.WIDTH(2 * W - 2), .ON(L_MUL != 0), .KEEP(1)) u_dinv_m (.clk(clk), .en(en),
        .d({ainv_w, ainv_w}), .q({ainv_lo, ainv_hi}));
    tni_preg #(.WIDTH(1), .ON(L_SEL != 0), .N(L_SEL)) u_dneg (.clk(clk), .en(en), .d(iv[W-1]), .q(neg_s));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[2])) u_mul_lo (.clk(clk), .en(en), .a(d_lo_c), .b({1'b0, ainv_lo}), .rm(RM_NEAR), .y(p_lo));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[2])) u_mul_hi (.clk(clk), .en(en), .a(d_hi_c), .b({1'b0, ainv_hi}), .rm(RM_FAR),  .y(p_hi));
    tni_preg #(.WIDTH(2 * W), .ON(CUTS[3])) u_c3 (.clk(clk), .en(en), .d({p_lo, p_hi}), .q({p_lo_c, p_hi_c}));
    assign t_near[i] = neg_s ? {!p_hi_c[W-1], p_hi_c[W-2:0]} : p_lo_c;
    assign t_far[i]  = neg_s ? {!p_lo_c[W-1], p_lo_c[W-2:0]} : p_hi_c;
end
endgenerate

// entry = max(max(nx, ny), max(nz, tmin)); exit = min(min(fx, fy), min(fz, tmax));
// cut 4 sits between the tree's two levels
wire [W-1:0] n01, n2m, f01, f2m, n01_c, n2m_c, f01_c, f2m_c, entry_c, exit_c, entry_w, exit_w;
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(1)) u_n01 (.a(t_near[0]), .b(t_near[1]), .y(n01));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(1)) u_n2m (.a(t_near[2]), .b(tmin_s), .y(n2m));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(0)) u_f01 (.a(t_far[0]), .b(t_far[1]), .y(f01));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(0)) u_f2m (.a(t_far[2]), .b(tmax_s), .y(f2m));
tni_preg #(.WIDTH(4 * W), .ON(CUTS[4])) u_c4 (.clk(clk), .en(en), .d({n01, n2m, f01, f2m}),
    .q({n01_c, n2m_c, f01_c, f2m_c}));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(1)) u_nen (.a(n01_c), .b(n2m_c), .y(entry_c));
tni_fpc_sel #(.EXP_W(EXP_W), .MAN_W(MAN_W), .IS_MAX(0)) u_fex (.a(f01_c), .b(f2m_c), .y(exit_c));

generate
if (BOX_ULPS != 0) begin : g_widen
    tni_fpc_step #(.EXP_W(EXP_W), .MAN_W(MAN_W), .K(-BOX_ULPS)) u_down (.x(entry_c), .y(entry_w));
    tni_fpc_step #(.EXP_W(EXP_W), .MAN_W(MAN_W), .K(BOX_ULPS))  u_up   (.x(exit_c),  .y(exit_w));
end else begin : g_exact
    assign entry_w = entry_c;
    assign exit_w  = exit_c;
end
endgenerate

wire [W-1:0] entry_f, exit_f;
tni_preg #(.WIDTH(2 * W), .ON(CUTS[5])) u_c5 (.clk(clk), .en(en), .d({entry_w, exit_w}),
    .q({entry_f, exit_f}));

/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_hit (.a(entry_f), .b(exit_f), .le(hit), .lt(unused_lt));
assign entry = entry_f;

endmodule

`resetall
