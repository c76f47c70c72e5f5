// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Watertight ray-triangle test (Woop, Benthin, Wald 2013), RNE, in the
// operation order of docs/numerics.md.  k = {kz, ky, kx} (2 bits each) and
// shear = (dx/dz, dy/dz, 1/dz) come from the host.  No wider-precision fallback:
// U, V, W cancelling to zero is a limit of the format.  CUTS places pipeline
// registers (advanced by en) at the cut points of tni_stages.vh; ok, t, u and v
// follow the inputs by tni_ncuts(CUTS) cycles (0: combinational).
module tni_tri_wt_c #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter [63:0] CUTS = 64'd0   // pipeline registers at the cut points (tni_stages.vh)
) (
    input  wire                         clk,
    input  wire                         en,       // the pipeline advances
    input  wire [3*(EXP_W+MAN_W+1)-1:0] org,
    input  wire [5:0]                   k,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] shear,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] v0,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] v1,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] v2,
    output wire                         ok,
    output wire [EXP_W+MAN_W:0]         t,
    output wire [EXP_W+MAN_W:0]         u,
    output wire [EXP_W+MAN_W:0]         v
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_layout.vh"
`include "tni_bus.vh"   // RM_* rounding modes
localparam [W-1:0] ZERO = {W{1'b0}};

`include "tni_stages.vh"
localparam integer P = MAN_W + 1;
localparam integer R = 18 + P;   // the cut point after the reciprocal
localparam [5:0]  C_SUB = {4'd0, CUTS[1:0]};
localparam [31:0] C_RCP = {{(31-P){1'b0}}, CUTS[17+P:17]};
localparam integer L_K     = tni_span(CUTS, 0, 1);     // k waits for A, B, C
localparam integer L_SHEAR = tni_span(CUTS, 0, 1);     // the shear waits for the lanes
localparam integer L_LANE  = tni_span(CUTS, 3, 4);     // p[kx], p[ky] wait for the shear products
localparam integer L_Z     = tni_span(CUTS, 5, 10);     // sz * p[kz] waits for U, V, W
localparam integer L_W     = tni_span(CUTS, 11, 12);   // W waits for U + V
localparam integer L_Q2    = tni_span(CUTS, 13, 14);   // W * cz waits for the first T sum
localparam integer L_DET   = tni_span(CUTS, 15, 16);   // det waits for T
localparam integer L_T     = tni_span(CUTS, 17, R);    // T waits for 1/det
localparam integer L_UVW   = tni_span(CUTS, 11, R);    // V, W wait for 1/det
localparam integer L_VERD  = tni_span(CUTS, 13, R + 2);   // U, V, W's signs wait for t
localparam integer L_DETOK = tni_span(CUTS, 17, R + 2);   // det != 0 waits for t

wire [3*W-1:0] A, B, C, shear_d;
wire [5:0]     k_d;
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0), .CUTS(C_SUB)) u_a (.clk(clk), .en(en), .a(v0), .b(org), .y(A));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0), .CUTS(C_SUB)) u_b (.clk(clk), .en(en), .a(v1), .b(org), .y(B));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0), .CUTS(C_SUB)) u_c (.clk(clk), .en(en), .a(v2), .b(org), .y(C));
tni_preg #(.WIDTH(6), .ON(L_K != 0), .N(L_K)) u_dk (.clk(clk), .en(en), .d(k), .q(k_d));
tni_preg #(.WIDTH(3 * W), .ON(L_SHEAR != 0), .N(L_SHEAR)) u_dshear (.clk(clk), .en(en),
    .d(shear), .q(shear_d));

function [EXP_W+MAN_W:0] lane;
    input [3*(EXP_W+MAN_W+1)-1:0] vec;
    input [1:0] idx;
    begin
        case (idx)
            2'd0:    lane = vec[0 +: W];
            2'd1:    lane = vec[W +: W];
            default: lane = vec[2*W +: W];
        endcase
    end
endfunction

// the lanes in k's order: a select of nine words on k, a stage of its own
// (cut 2).  p[kz] of A, B, C and the shear each feed three multiplies: their
// cut 2 registers are a copy per multiply (tni_preg KEEP), in g_sh
wire [W-1:0] a0, a1, b0, b1, c0, c1;
wire [3*W-1:0] p_kz = {lane(C, k_d[5:4]), lane(B, k_d[5:4]), lane(A, k_d[5:4])};
tni_preg #(.WIDTH(6 * W), .ON(CUTS[2])) u_clane (.clk(clk), .en(en),
    .d({lane(A, k_d[1:0]), lane(A, k_d[3:2]), lane(B, k_d[1:0]), lane(B, k_d[3:2]),
        lane(C, k_d[1:0]), lane(C, k_d[3:2])}),
    .q({a0, a1, b0, b1, c0, c1}));

// sheared 2D coordinates: x = p[kx] - sx * p[kz], y = p[ky] - sy * p[kz];
// and the z scale sz * p[kz] that T needs later.  Product 3j + i is
// shear[i] * p[kz] of vertex j.
wire [9*W-1:0] sp;
genvar j, i;
generate
for (j = 0; j < 3; j = j + 1) begin : g_sv
    for (i = 0; i < 3; i = i + 1) begin : g_sh
        wire [W-1:0] s_m, p_m;
        tni_preg #(.WIDTH(2 * W), .ON(CUTS[2]), .KEEP(1)) u_in (.clk(clk), .en(en),
            .d({shear_d[i*W +: W], p_kz[j*W +: W]}), .q({s_m, p_m}));
        tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[3])) u_m (.clk(clk), .en(en), .a(s_m), .b(p_m), .rm(RM_RNE), .y(sp[(3*j+i)*W +: W]));
    end
end
endgenerate
wire [W-1:0] sxa = sp[0 +: W],   sya = sp[W +: W],   az = sp[2*W +: W];
wire [W-1:0] sxb = sp[3*W +: W], syb = sp[4*W +: W], bz = sp[5*W +: W];
wire [W-1:0] sxc = sp[6*W +: W], syc = sp[7*W +: W], cz = sp[8*W +: W];
wire [W-1:0] sxa_c, sya_c, sxb_c, syb_c, sxc_c, syc_c, az_c, bz_c, cz_c, az_d, bz_d, cz_d;
wire [W-1:0] a0_d, a1_d, b0_d, b1_d, c0_d, c1_d;
tni_preg #(.WIDTH(9 * W), .ON(CUTS[4])) u_c4 (.clk(clk), .en(en),
    .d({sxa, sya, sxb, syb, sxc, syc, az, bz, cz}),
    .q({sxa_c, sya_c, sxb_c, syb_c, sxc_c, syc_c, az_c, bz_c, cz_c}));
tni_preg #(.WIDTH(6 * W), .ON(L_LANE != 0), .N(L_LANE)) u_dlane (.clk(clk), .en(en),
    .d({a0, a1, b0, b1, c0, c1}), .q({a0_d, a1_d, b0_d, b1_d, c0_d, c1_d}));
tni_preg #(.WIDTH(3 * W), .ON(L_Z != 0), .N(L_Z)) u_dz (.clk(clk), .en(en),
    .d({az_c, bz_c, cz_c}), .q({az_d, bz_d, cz_d}));

wire [W-1:0] ax, ay, bx, by, cx, cy;
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[5])) u_s0 (.clk(clk), .en(en), .a(a0_d), .b(sxa_c), .sub(1'b1), .rm(RM_RNE), .y(ax));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[5])) u_s1 (.clk(clk), .en(en), .a(a1_d), .b(sya_c), .sub(1'b1), .rm(RM_RNE), .y(ay));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[5])) u_s2 (.clk(clk), .en(en), .a(b0_d), .b(sxb_c), .sub(1'b1), .rm(RM_RNE), .y(bx));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[5])) u_s3 (.clk(clk), .en(en), .a(b1_d), .b(syb_c), .sub(1'b1), .rm(RM_RNE), .y(by));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[5])) u_s4 (.clk(clk), .en(en), .a(c0_d), .b(sxc_c), .sub(1'b1), .rm(RM_RNE), .y(cx));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[5])) u_s5 (.clk(clk), .en(en), .a(c1_d), .b(syc_c), .sub(1'b1), .rm(RM_RNE), .y(cy));

// edge functions U = cx*by - cy*bx, V = ax*cy - ay*cx, W = bx*ay - by*ax
// each of ax .. cy feeds two multiplies: their cut 6 registers are a copy per
// multiply (tni_preg KEEP)
wire [6*W-1:0] e_a = {by, bx, ay, ax, cy, cx}, e_b = {ax, ay, cx, cy, bx, by};
wire [6*W-1:0] pe;
generate
for (i = 0; i < 6; i = i + 1) begin : g_e
    wire [W-1:0] ea, eb;
    tni_preg #(.WIDTH(2 * W), .ON(CUTS[6]), .KEEP(1)) u_in (.clk(clk), .en(en),
        .d({e_a[i*W +: W], e_b[i*W +: W]}), .q({ea, eb}));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[7])) u_e (.clk(clk), .en(en), .a(ea), .b(eb), .rm(RM_RNE), .y(pe[i*W +: W]));
end
endgenerate
wire [W-1:0] p0 = pe[0 +: W], p1 = pe[W +: W], p2 = pe[2*W +: W],
             p3 = pe[3*W +: W], p4 = pe[4*W +: W], p5 = pe[5*W +: W];
wire [W-1:0] p0_c, p1_c, p2_c, p3_c, p4_c, p5_c, eu_s, ev_s, ew_s, eu, ev, ew;
tni_preg #(.WIDTH(6 * W), .ON(CUTS[8])) u_c8 (.clk(clk), .en(en),
    .d({p0, p1, p2, p3, p4, p5}), .q({p0_c, p1_c, p2_c, p3_c, p4_c, p5_c}));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[9])) u_eu (.clk(clk), .en(en), .a(p0_c), .b(p1_c), .sub(1'b1), .rm(RM_RNE), .y(eu_s));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[9])) u_ev (.clk(clk), .en(en), .a(p2_c), .b(p3_c), .sub(1'b1), .rm(RM_RNE), .y(ev_s));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[9])) u_ew (.clk(clk), .en(en), .a(p4_c), .b(p5_c), .sub(1'b1), .rm(RM_RNE), .y(ew_s));
tni_preg #(.WIDTH(3 * W), .ON(CUTS[10])) u_c10 (.clk(clk), .en(en), .d({eu_s, ev_s, ew_s}), .q({eu, ev, ew}));

wire u_neg, v_neg, w_neg, u_pos, v_pos, w_pos;
/* verilator lint_off UNUSEDSIGNAL */
wire le0, le1, le2, le3, le4, le5;
/* verilator lint_on UNUSEDSIGNAL */
// the signs of U, V, W a stage later, off the loaded outputs of cut 10
wire [W-1:0] eu_w, ev_w, ew_w;
tni_preg #(.WIDTH(3 * W), .ON(L_W != 0), .N(L_W)) u_dw (.clk(clk), .en(en), .d({eu, ev, ew}),
    .q({eu_w, ev_w, ew_w}));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sg0 (.a(eu_w), .b(ZERO), .lt(u_neg), .le(le0));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sg1 (.a(ev_w), .b(ZERO), .lt(v_neg), .le(le1));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sg2 (.a(ew_w), .b(ZERO), .lt(w_neg), .le(le2));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sg3 (.a(ZERO), .b(eu_w), .lt(u_pos), .le(le3));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sg4 (.a(ZERO), .b(ev_w), .lt(v_pos), .le(le4));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_sg5 (.a(ZERO), .b(ew_w), .lt(w_pos), .le(le5));
wire in_tri = !((u_neg || v_neg || w_neg) && (u_pos || v_pos || w_pos));

// det = (U + V) + W; T = (U*az + V*bz) + W*cz
wire [W-1:0] suv, suv_c, det_s, det, det_d, q0, q1, q2, q0_c, q1_c, q2_c, q2_d, q01, q01_c, tt_s, tt, tt_d;
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[11])) u_d0 (.clk(clk), .en(en), .a(eu), .b(ev), .sub(1'b0), .rm(RM_RNE), .y(suv));
// U, V, W's multiplies have cut 10 registers of their own (KEEP): those of
// u_c10 also feed the adds and the delays
wire [W-1:0] eu_q, ev_q, ew_q;
tni_preg #(.WIDTH(3 * W), .ON(CUTS[10]), .KEEP(1)) u_c10q (.clk(clk), .en(en), .d({eu_s, ev_s, ew_s}), .q({eu_q, ev_q, ew_q}));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[11])) u_q0 (.clk(clk), .en(en), .a(eu_q), .b(az_d), .rm(RM_RNE), .y(q0));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[11])) u_q1 (.clk(clk), .en(en), .a(ev_q), .b(bz_d), .rm(RM_RNE), .y(q1));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[11])) u_q2 (.clk(clk), .en(en), .a(ew_q), .b(cz_d), .rm(RM_RNE), .y(q2));
tni_preg #(.WIDTH(4 * W), .ON(CUTS[12])) u_c12 (.clk(clk), .en(en), .d({suv, q0, q1, q2}), .q({suv_c, q0_c, q1_c, q2_c}));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[13])) u_d1 (.clk(clk), .en(en), .a(suv_c), .b(ew_w), .sub(1'b0), .rm(RM_RNE), .y(det_s));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[13])) u_t0 (.clk(clk), .en(en), .a(q0_c), .b(q1_c), .sub(1'b0), .rm(RM_RNE), .y(q01));
tni_preg #(.WIDTH(2 * W), .ON(CUTS[14])) u_c14 (.clk(clk), .en(en), .d({det_s, q01}), .q({det, q01_c}));
tni_preg #(.WIDTH(W), .ON(L_Q2 != 0), .N(L_Q2)) u_dq2 (.clk(clk), .en(en), .d(q2_c), .q(q2_d));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[15])) u_t1 (.clk(clk), .en(en), .a(q01_c), .b(q2_d), .sub(1'b0), .rm(RM_RNE), .y(tt_s));
tni_preg #(.WIDTH(W), .ON(CUTS[16])) u_c16 (.clk(clk), .en(en), .d(tt_s), .q(tt));
tni_preg #(.WIDTH(W), .ON(L_DET != 0), .N(L_DET)) u_ddet (.clk(clk), .en(en), .d(det), .q(det_d));

// 1/det, then t, u, v
wire [W-1:0] r, r_t, r_u, r_v, ev_d, ew_d, t_p, u_p, v_p;
tni_fpc_rcp #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUTS(C_RCP)) u_rcp (.clk(clk), .en(en), .x(det_d), .y(r));
// 1/det's register: a copy for each of t, u and v (KEEP)
tni_preg #(.WIDTH(3 * W), .ON(CUTS[R]), .KEEP(1)) u_cr (.clk(clk), .en(en), .d({r, r, r}), .q({r_t, r_u, r_v}));
tni_preg #(.WIDTH(W), .ON(L_T != 0), .N(L_T)) u_dt (.clk(clk), .en(en), .d(tt), .q(tt_d));
tni_preg #(.WIDTH(2 * W), .ON(L_UVW != 0), .N(L_UVW)) u_duvw (.clk(clk), .en(en), .d({ev, ew}), .q({ev_d, ew_d}));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+1])) u_t (.clk(clk), .en(en), .a(tt_d), .b(r_t), .rm(RM_RNE), .y(t_p));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+1])) u_u (.clk(clk), .en(en), .a(ev_d), .b(r_u), .rm(RM_RNE), .y(u_p));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[R+1])) u_v (.clk(clk), .en(en), .a(ew_d), .b(r_v), .rm(RM_RNE), .y(v_p));
tni_preg #(.WIDTH(3 * W), .ON(CUTS[R+2])) u_cm (.clk(clk), .en(en), .d({t_p, u_p, v_p}), .q({t, u, v}));

// the verdict: inside, det != 0, t not NaN
wire in_tri_d, det_ok_d;
tni_preg #(.WIDTH(1), .ON(L_VERD != 0), .N(L_VERD)) u_dverd (.clk(clk), .en(en), .d(in_tri), .q(in_tri_d));
tni_preg #(.WIDTH(1), .ON(L_DETOK != 0), .N(L_DETOK)) u_ddok (.clk(clk), .en(en),
    .d(det_d[W-2:MAN_W] != 0), .q(det_ok_d));
wire t_nan = (&t[W-2:MAN_W]) && (t[MAN_W-1:0] != 0);
assign ok = in_tri_d && det_ok_d && !t_nan;

endmodule

`resetall
