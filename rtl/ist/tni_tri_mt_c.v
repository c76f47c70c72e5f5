// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Moller-Trumbore ray-triangle test, combinational, RNE, in the operation order
// of docs/numerics.md.  ok: det != 0, u >= 0, v >= 0, u + v <= 1.
module tni_tri_mt_c #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23   // fraction bits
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

wire [3*W-1:0] e1, e2, pv, tv, qv;
/* verilator lint_off UNUSEDSIGNAL */
wire [3*W-1:0] det3, un3, vn3, tn3;   // dot products use the x lane only
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0)) u_e1 (.clk(clk), .en(en), .a(v1), .b(v0), .y(e1));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0)) u_e2 (.clk(clk), .en(en), .a(v2), .b(v0), .y(e2));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(1)) u_pv (.clk(clk), .en(en), .a(dir), .b(e2), .y(pv));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2)) u_det (.clk(clk), .en(en), .a(e1), .b(pv), .y(det3));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(0)) u_tv (.clk(clk), .en(en), .a(org), .b(v0), .y(tv));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2)) u_un (.clk(clk), .en(en), .a(tv), .b(pv), .y(un3));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(1)) u_qv (.clk(clk), .en(en), .a(tv), .b(e1), .y(qv));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2)) u_vn (.clk(clk), .en(en), .a(dir), .b(qv), .y(vn3));
tni_fpc_vec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OP(2)) u_tn (.clk(clk), .en(en), .a(e2), .b(qv), .y(tn3));

wire [W-1:0] det = det3[W-1:0];
wire [W-1:0] r, uv;
tni_fpc_rcp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_rcp (.x(det), .y(r));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_t (.clk(clk), .en(en), .a(tn3[W-1:0]), .b(r), .rm(RM_RNE), .y(t));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_u (.clk(clk), .en(en), .a(un3[W-1:0]), .b(r), .rm(RM_RNE), .y(u));
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_v (.clk(clk), .en(en), .a(vn3[W-1:0]), .b(r), .rm(RM_RNE), .y(v));
tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_uv (.clk(clk), .en(en), .a(u), .b(v), .sub(1'b0), .rm(RM_RNE), .y(uv));

wire u_ge0, v_ge0, uv_le1;
/* verilator lint_off UNUSEDSIGNAL */
wire lt0, lt1, lt2;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c0 (.a(ZERO), .b(u), .le(u_ge0), .lt(lt0));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c1 (.a(ZERO), .b(v), .le(v_ge0), .lt(lt1));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_c2 (.a(uv), .b(ONE), .le(uv_le1), .lt(lt2));

assign ok = (det[W-2:MAN_W] != 0) && u_ge0 && v_ge0 && uv_le1;

endmodule

`resetall
