// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Watertight ray-triangle test (Woop, Benthin, Wald 2013), combinational, RNE,
// in the operation order of docs/numerics.md.  k = {kz, ky, kx} (2 bits each)
// and shear = (dx/dz, dy/dz, 1/dz) come from the host.  No wider-precision
// fallback: U, V, W cancelling to zero is a limit of the format.
module tni_tri_wt_c #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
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

wire [3*W-1:0] A, B, C;
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0)) u_a (.clk(clk), .en(en), .a(v0), .b(org), .y(A));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0)) u_b (.clk(clk), .en(en), .a(v1), .b(org), .y(B));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0)) u_c (.clk(clk), .en(en), .a(v2), .b(org), .y(C));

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

wire [W-1:0] sx = shear[0 +: W], sy = shear[W +: W], sz = shear[2*W +: W];
wire [W-1:0] a0 = lane(A, k[1:0]), a1 = lane(A, k[3:2]), a2 = lane(A, k[5:4]);
wire [W-1:0] b0 = lane(B, k[1:0]), b1 = lane(B, k[3:2]), b2 = lane(B, k[5:4]);
wire [W-1:0] c0 = lane(C, k[1:0]), c1 = lane(C, k[3:2]), c2 = lane(C, k[5:4]);

// sheared 2D coordinates: x = p[kx] - sx * p[kz], y = p[ky] - sy * p[kz]
wire [W-1:0] sxa, sya, sxb, syb, sxc, syc, ax, ay, bx, by, cx, cy;
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_m0 (.clk(clk), .en(en), .a(sx), .b(a2), .rm(RM_RNE), .y(sxa));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_m1 (.clk(clk), .en(en), .a(sy), .b(a2), .rm(RM_RNE), .y(sya));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_m2 (.clk(clk), .en(en), .a(sx), .b(b2), .rm(RM_RNE), .y(sxb));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_m3 (.clk(clk), .en(en), .a(sy), .b(b2), .rm(RM_RNE), .y(syb));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_m4 (.clk(clk), .en(en), .a(sx), .b(c2), .rm(RM_RNE), .y(sxc));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_m5 (.clk(clk), .en(en), .a(sy), .b(c2), .rm(RM_RNE), .y(syc));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s0 (.clk(clk), .en(en), .a(a0), .b(sxa), .sub(1'b1), .rm(RM_RNE), .y(ax));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s1 (.clk(clk), .en(en), .a(a1), .b(sya), .sub(1'b1), .rm(RM_RNE), .y(ay));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s2 (.clk(clk), .en(en), .a(b0), .b(sxb), .sub(1'b1), .rm(RM_RNE), .y(bx));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s3 (.clk(clk), .en(en), .a(b1), .b(syb), .sub(1'b1), .rm(RM_RNE), .y(by));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s4 (.clk(clk), .en(en), .a(c0), .b(sxc), .sub(1'b1), .rm(RM_RNE), .y(cx));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s5 (.clk(clk), .en(en), .a(c1), .b(syc), .sub(1'b1), .rm(RM_RNE), .y(cy));

// edge functions U = cx*by - cy*bx, V = ax*cy - ay*cx, W = bx*ay - by*ax
wire [W-1:0] p0, p1, p2, p3, p4, p5, eu, ev, ew;
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_e0 (.clk(clk), .en(en), .a(cx), .b(by), .rm(RM_RNE), .y(p0));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_e1 (.clk(clk), .en(en), .a(cy), .b(bx), .rm(RM_RNE), .y(p1));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_e2 (.clk(clk), .en(en), .a(ax), .b(cy), .rm(RM_RNE), .y(p2));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_e3 (.clk(clk), .en(en), .a(ay), .b(cx), .rm(RM_RNE), .y(p3));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_e4 (.clk(clk), .en(en), .a(bx), .b(ay), .rm(RM_RNE), .y(p4));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_e5 (.clk(clk), .en(en), .a(by), .b(ax), .rm(RM_RNE), .y(p5));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_eu (.clk(clk), .en(en), .a(p0), .b(p1), .sub(1'b1), .rm(RM_RNE), .y(eu));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ev (.clk(clk), .en(en), .a(p2), .b(p3), .sub(1'b1), .rm(RM_RNE), .y(ev));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_ew (.clk(clk), .en(en), .a(p4), .b(p5), .sub(1'b1), .rm(RM_RNE), .y(ew));

wire u_neg, v_neg, w_neg, u_pos, v_pos, w_pos;
/* verilator lint_off UNUSEDSIGNAL */
wire le0, le1, le2, le3, le4, le5;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c0 (.a(eu), .b(ZERO), .lt(u_neg), .le(le0));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c1 (.a(ev), .b(ZERO), .lt(v_neg), .le(le1));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c2 (.a(ew), .b(ZERO), .lt(w_neg), .le(le2));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c3 (.a(ZERO), .b(eu), .lt(u_pos), .le(le3));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c4 (.a(ZERO), .b(ev), .lt(v_pos), .le(le4));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c5 (.a(ZERO), .b(ew), .lt(w_pos), .le(le5));
wire in_tri = !((u_neg || v_neg || w_neg) && (u_pos || v_pos || w_pos));

// det = (U + V) + W; T = (U*az + V*bz) + W*cz with az = sz * a[kz] etc.
wire [W-1:0] suv, det, az, bz, cz, q0, q1, q2, q01, tt, r;
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_d0 (.clk(clk), .en(en), .a(eu), .b(ev), .sub(1'b0), .rm(RM_RNE), .y(suv));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_d1 (.clk(clk), .en(en), .a(suv), .b(ew), .sub(1'b0), .rm(RM_RNE), .y(det));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_z0 (.clk(clk), .en(en), .a(sz), .b(a2), .rm(RM_RNE), .y(az));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_z1 (.clk(clk), .en(en), .a(sz), .b(b2), .rm(RM_RNE), .y(bz));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_z2 (.clk(clk), .en(en), .a(sz), .b(c2), .rm(RM_RNE), .y(cz));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_q0 (.clk(clk), .en(en), .a(eu), .b(az), .rm(RM_RNE), .y(q0));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_q1 (.clk(clk), .en(en), .a(ev), .b(bz), .rm(RM_RNE), .y(q1));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_q2 (.clk(clk), .en(en), .a(ew), .b(cz), .rm(RM_RNE), .y(q2));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t0 (.clk(clk), .en(en), .a(q0), .b(q1), .sub(1'b0), .rm(RM_RNE), .y(q01));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t1 (.clk(clk), .en(en), .a(q01), .b(q2), .sub(1'b0), .rm(RM_RNE), .y(tt));
tni_fpc_rcp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_rcp (.x(det), .y(r));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t (.clk(clk), .en(en), .a(tt), .b(r), .rm(RM_RNE), .y(t));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_u (.clk(clk), .en(en), .a(ev), .b(r), .rm(RM_RNE), .y(u));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_v (.clk(clk), .en(en), .a(ew), .b(r), .rm(RM_RNE), .y(v));

wire t_nan = (&t[W-2:MAN_W]) && (t[MAN_W-1:0] != 0);
assign ok = in_tri && (det[W-2:MAN_W] != 0) && !t_nan;

endmodule

`resetall
