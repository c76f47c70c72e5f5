// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// 3-vector helpers on packed vectors (x | y << W | z << 2W), RNE:
// OP = 0: y = a - b (per component); OP = 1: y = cross(a, b);
// OP = 2: y.x = dot(a, b) = (a.x*b.x + a.y*b.y) + a.z*b.z (y.y, y.z zero).
// CUTS places pipeline registers (advanced by en) at the cut points of the
// operation chain, in dataflow order, two per operation (inside it, tni_fpc_*
// CUT, and after it):
//   OP 0: [0] in the subtract  [1] after it
//   OP 1: [0] in the multiplies [1] after them [2] in the subtracts [3] after them
//   OP 2: [0] in the multiplies [1] after them [2] in the first add [3] after it
//         [4] in the second add [5] after it
// y follows a and b by tni_ncuts of the used bits (0: combinational).
module tni_fpc_vec #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter OP    = 0,   // 0 sub, 1 cross, 2 dot
    parameter [5:0] CUTS = 6'd0   // pipeline registers at the cut points
) (
    input  wire                         clk,
    input  wire                         en,       // the pipeline advances
    input  wire [3*(EXP_W+MAN_W+1)-1:0] a,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] b,
    output wire [3*(EXP_W+MAN_W+1)-1:0] y
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_layout.vh"
`include "tni_bus.vh"   // RM_* rounding modes

wire [W-1:0] ax = a[0 +: W], ay = a[W +: W], az = a[2*W +: W];
wire [W-1:0] bx = b[0 +: W], by = b[W +: W], bz = b[2*W +: W];

generate
if (OP == 0) begin : g_sub
    wire [W-1:0] x, yy, z;
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_x (.clk(clk), .en(en), .a(ax), .b(bx), .sub(1'b1), .rm(RM_RNE), .y(x));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_y (.clk(clk), .en(en), .a(ay), .b(by), .sub(1'b1), .rm(RM_RNE), .y(yy));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_z (.clk(clk), .en(en), .a(az), .b(bz), .sub(1'b1), .rm(RM_RNE), .y(z));
    tni_preg #(.WIDTH(3 * W), .ON(CUTS[1])) u_c1 (.clk(clk), .en(en), .d({z, yy, x}), .q(y));
end else if (OP == 1) begin : g_cross
    // x = ay*bz - az*by, y = az*bx - ax*bz, z = ax*by - ay*bx
    wire [W-1:0] p0, p1, p2, p3, p4, p5, q0, q1, q2, q3, q4, q5, x, yy, z;
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p0 (.clk(clk), .en(en), .a(ay), .b(bz), .rm(RM_RNE), .y(p0));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p1 (.clk(clk), .en(en), .a(az), .b(by), .rm(RM_RNE), .y(p1));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p2 (.clk(clk), .en(en), .a(az), .b(bx), .rm(RM_RNE), .y(p2));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p3 (.clk(clk), .en(en), .a(ax), .b(bz), .rm(RM_RNE), .y(p3));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p4 (.clk(clk), .en(en), .a(ax), .b(by), .rm(RM_RNE), .y(p4));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p5 (.clk(clk), .en(en), .a(ay), .b(bx), .rm(RM_RNE), .y(p5));
    tni_preg #(.WIDTH(6 * W), .ON(CUTS[1])) u_c1 (.clk(clk), .en(en), .d({p5, p4, p3, p2, p1, p0}),
        .q({q5, q4, q3, q2, q1, q0}));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[2])) u_x (.clk(clk), .en(en), .a(q0), .b(q1), .sub(1'b1), .rm(RM_RNE), .y(x));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[2])) u_y (.clk(clk), .en(en), .a(q2), .b(q3), .sub(1'b1), .rm(RM_RNE), .y(yy));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[2])) u_z (.clk(clk), .en(en), .a(q4), .b(q5), .sub(1'b1), .rm(RM_RNE), .y(z));
    tni_preg #(.WIDTH(3 * W), .ON(CUTS[3])) u_c3 (.clk(clk), .en(en), .d({z, yy, x}), .q(y));
end else begin : g_dot
    wire [W-1:0] px, py, pz, qx, qy, qz, sxy, sxy_c, d;
    // z's product waits for the first add
    localparam integer L_Z = {31'd0, CUTS[2]} + {31'd0, CUTS[3]};
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_px (.clk(clk), .en(en), .a(ax), .b(bx), .rm(RM_RNE), .y(px));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_py (.clk(clk), .en(en), .a(ay), .b(by), .rm(RM_RNE), .y(py));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_pz (.clk(clk), .en(en), .a(az), .b(bz), .rm(RM_RNE), .y(pz));
    tni_preg #(.WIDTH(3 * W), .ON(CUTS[1])) u_c1 (.clk(clk), .en(en), .d({pz, py, px}), .q({qz, qy, qx}));
    wire [W-1:0] qz_s;
    tni_preg #(.WIDTH(W), .ON(L_Z != 0), .N(L_Z)) u_dz (.clk(clk), .en(en), .d(qz), .q(qz_s));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[2])) u_s0 (.clk(clk), .en(en), .a(qx), .b(qy), .sub(1'b0), .rm(RM_RNE), .y(sxy));
    tni_preg #(.WIDTH(W), .ON(CUTS[3])) u_c3 (.clk(clk), .en(en), .d(sxy), .q(sxy_c));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[4])) u_s1 (.clk(clk), .en(en), .a(sxy_c), .b(qz_s), .sub(1'b0), .rm(RM_RNE), .y(d));
    tni_preg #(.WIDTH(W), .ON(CUTS[5])) u_c5 (.clk(clk), .en(en), .d(d), .q(y[W-1:0]));
    assign y[3*W-1:W] = {(2*W){1'b0}};
end
endgenerate

endmodule

`resetall
