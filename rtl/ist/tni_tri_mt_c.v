// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Moller-Trumbore ray-triangle test, RNE, in the operation order of
// docs/numerics.md.  ok: det != 0, u >= 0, v >= 0, u + v <= 1.  CUTS places
// pipeline registers (advanced by en) at the cut points of tni_stages.vh; ok, t,
// u and v follow the inputs by tni_ncuts(CUTS) cycles (0: combinational).  The
// verdict logic after the last cut point is left for the unit around the core,
// which adds its acceptance compares to the same stage.
module tni_tri_mt_c #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter [63:0] CUTS = 64'd0   // pipeline registers at the cut points (tni_stages.vh)
) (
    input  wire                         clk,
    input  wire                         en,       // the pipeline advances
    input  wire [3*(EXP_W+MAN_W+1)-1:0] org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] dir,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] v0,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] v1,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] v2,
    output wire                         ok,
    output wire [EXP_W+MAN_W:0]         t,
    output wire [EXP_W+MAN_W:0]         u,
    output wire [EXP_W+MAN_W:0]         v
);

localparam W  = EXP_W + MAN_W + 1;
`include "tni_layout.vh"
`include "tni_bus.vh"   // RM_* rounding modes
localparam [W-1:0] ONE  = {2'b00, {(EXP_W-1){1'b1}}, {MAN_W{1'b0}}};
localparam [W-1:0] ZERO = {W{1'b0}};
`include "tni_stages.vh"
localparam integer P = MAN_W + 1;
localparam integer R = 13 + P;   // the cut point after the reciprocal
// the registers at the cut points after the subtracts (1) and the cross
// products (5) sit in front of the multiplies they feed, a copy per multiply
// (tni_fpc_vec IN_CUT), and those after the reciprocal (R) a copy for each of
// t, u and v: one register would drive the partial products of two or three
localparam [5:0]  C_SUB   = {5'd0, CUTS[0]};
localparam [5:0]  C_CROSS = {3'd0, CUTS[4:2]};
localparam [5:0]  C_DOT   = CUTS[11:6];
localparam [31:0] C_RCP   = {{(31-P){1'b0}}, CUTS[12+P:12]};
localparam integer L_CROSS = tni_span(CUTS, 1, 4);    // operands that skip the cross products
localparam integer L_RCP   = tni_span(CUTS, 12, R);   // ... the reciprocal
localparam integer L_UV    = tni_span(CUTS, R + 3, R + 4);   // ... u + v

// e1, e2, tv; pv, qv; the four dot products
wire [3*W-1:0] dir_c, dir_d, e1, e2, tv, e1_d, e2_d, tv_d, pv, qv;
/* verilator lint_off UNUSEDSIGNAL */
wire [3*W-1:0] det3, un3, vn3, tn3;   // dot products use the x lane only
/* verilator lint_on UNUSEDSIGNAL */
tni_preg #(.WIDTH(3 * W), .ON(CUTS[0]), .N(1)) u_ddir0 (
    .clk(clk), .en(en), .d(dir), .q(dir_c));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0), .CUTS(C_SUB)) u_e1 (.clk(clk), .en(en), .a(v1), .b(v0), .y(e1));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0), .CUTS(C_SUB)) u_e2 (.clk(clk), .en(en), .a(v2), .b(v0), .y(e2));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0), .CUTS(C_SUB)) u_tv (.clk(clk), .en(en), .a(org), .b(v0), .y(tv));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(1), .CUTS(C_CROSS), .IN_CUT(CUTS[1])) u_pv (.clk(clk), .en(en), .a(dir_c), .b(e2), .y(pv));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(1), .CUTS(C_CROSS), .IN_CUT(CUTS[1])) u_qv (.clk(clk), .en(en), .a(tv), .b(e1), .y(qv));
tni_preg #(.WIDTH(12 * W), .ON(L_CROSS != 0), .N(L_CROSS)) u_dcross (.clk(clk), .en(en),
    .d({dir_c, e1, e2, tv}), .q({dir_d, e1_d, e2_d, tv_d}));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2), .CUTS(C_DOT), .IN_CUT(CUTS[5])) u_det (.clk(clk), .en(en), .a(e1_d), .b(pv), .y(det3));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2), .CUTS(C_DOT), .IN_CUT(CUTS[5])) u_un (.clk(clk), .en(en), .a(tv_d), .b(pv), .y(un3));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2), .CUTS(C_DOT), .IN_CUT(CUTS[5])) u_vn (.clk(clk), .en(en), .a(dir_d), .b(qv), .y(vn3));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2), .CUTS(C_DOT), .IN_CUT(CUTS[5])) u_tn (.clk(clk), .en(en), .a(e2_d), .b(qv), .y(tn3));

// 1/det, then t, u, v; the numerators and det's verdict wait for the reciprocal
wire [W-1:0] det = det3[W-1:0];
wire [W-1:0] r, r_t, r_u, r_v, tn, un, vn, t_m, u_m, v_m, uv, uv_c;
wire         det_ok = det[W-2:MAN_W] != 0;
wire         det_ok_d;
tni_fpc_rcp #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUTS(C_RCP)) u_rcp (.clk(clk), .en(en), .x(det), .y(r));
tni_preg #(.WIDTH(3 * W), .ON(CUTS[R]), .KEEP(1)) u_cr (.clk(clk), .en(en), .d({r, r, r}), .q({r_t, r_u, r_v}));
tni_preg #(.WIDTH(3 * W), .ON(L_RCP != 0), .N(L_RCP)) u_drcp (.clk(clk), .en(en),
    .d({tn3[W-1:0], un3[W-1:0], vn3[W-1:0]}), .q({tn, un, vn}));
tni_preg #(.WIDTH(1), .ON(tni_span(CUTS, 12, R + 4) != 0), .N(tni_span(CUTS, 12, R + 4))) u_ddet (
    .clk(clk), .en(en), .d(det_ok), .q(det_ok_d));
wire [W-1:0] t_p, u_p, v_p;
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+1])) u_t (.clk(clk), .en(en), .a(tn), .b(r_t), .rm(RM_RNE), .y(t_p));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+1])) u_u (.clk(clk), .en(en), .a(un), .b(r_u), .rm(RM_RNE), .y(u_p));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+1])) u_v (.clk(clk), .en(en), .a(vn), .b(r_v), .rm(RM_RNE), .y(v_p));
tni_preg #(.WIDTH(3 * W), .ON(CUTS[R+2])) u_cm (.clk(clk), .en(en), .d({t_p, u_p, v_p}), .q({t_m, u_m, v_m}));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+3])) u_uv (.clk(clk), .en(en), .a(u_m), .b(v_m), .sub(1'b0), .rm(RM_RNE), .y(uv));
tni_preg #(.WIDTH(W), .ON(CUTS[R+4])) u_cuv (.clk(clk), .en(en), .d(uv), .q(uv_c));
tni_preg #(.WIDTH(3 * W), .ON(L_UV != 0), .N(L_UV)) u_duv (.clk(clk), .en(en),
    .d({t_m, u_m, v_m}), .q({t, u, v}));

wire u_ge0, v_ge0, uv_le1;
/* verilator lint_off UNUSEDSIGNAL */
wire lt0, lt1, lt2;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c0 (.a(ZERO), .b(u), .le(u_ge0), .lt(lt0));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c1 (.a(ZERO), .b(v), .le(v_ge0), .lt(lt1));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c2 (.a(uv_c), .b(ONE), .le(uv_le1), .lt(lt2));

assign ok = det_ok_d && u_ge0 && v_ge0 && uv_le1;

endmodule

`resetall
