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
// IN_CUT = 1 (OP 1, 2) registers the operands first, a copy per multiply
// (tni_preg KEEP): a register at the output of the operation before would drive
// the partial products of two multiplies.
// y follows a and b by IN_CUT plus tni_ncuts of the used bits (0: combinational).
module tni_fpc_vec #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter OP     = 0,   // 0 sub, 1 cross, 2 dot
    parameter [5:0] CUTS = 6'd0,  // pipeline registers at the cut points
    parameter IN_CUT = 0    // OP 1, 2: 1 registers the operands, a copy per multiply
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

generate
if (OP == 0) begin : g_sub
    wire [W-1:0] ax = a[0 +: W], ay = a[W +: W], az = a[2*W +: W];
    wire [W-1:0] bx = b[0 +: W], by = b[W +: W], bz = b[2*W +: W];
    wire [W-1:0] x, yy, z;
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_x (.clk(clk), .en(en), .a(ax), .b(bx), .sub(1'b1), .rm(RM_RNE), .y(x));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_y (.clk(clk), .en(en), .a(ay), .b(by), .sub(1'b1), .rm(RM_RNE), .y(yy));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_z (.clk(clk), .en(en), .a(az), .b(bz), .sub(1'b1), .rm(RM_RNE), .y(z));
    tni_preg #(.WIDTH(3 * W), .ON(CUTS[1])) u_c1 (.clk(clk), .en(en), .d({z, yy, x}), .q(y));
end else if (OP == 1) begin : g_cross
    // x = ay*bz - az*by, y = az*bx - ax*bz, z = ax*by - ay*bx: product k is
    // a[A_IX[k]] * b[B_IX[k]]
    localparam [11:0] A_IX = {2'd1, 2'd0, 2'd0, 2'd2, 2'd2, 2'd1};
    localparam [11:0] B_IX = {2'd0, 2'd1, 2'd2, 2'd0, 2'd1, 2'd2};
    wire [6*W-1:0] pk;
    genvar k;
    for (k = 0; k < 6; k = k + 1) begin : g_p
        wire [W-1:0] ak, bk;
        tni_preg #(.WIDTH(2 * W), .ON(IN_CUT), .KEEP(1)) u_in (.clk(clk), .en(en),
            .d({a[A_IX[2*k +: 2]*W +: W], b[B_IX[2*k +: 2]*W +: W]}), .q({ak, bk}));
        tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_p (.clk(clk), .en(en), .a(ak), .b(bk), .rm(RM_RNE), .y(pk[k*W +: W]));
    end
    wire [W-1:0] p0 = pk[0 +: W], p1 = pk[W +: W], p2 = pk[2*W +: W],
                 p3 = pk[3*W +: W], p4 = pk[4*W +: W], p5 = pk[5*W +: W];
    wire [W-1:0] q0, q1, q2, q3, q4, q5, x, yy, z;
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
    wire [3*W-1:0] ai, bi;   // each lane feeds one multiply: one register for each
    tni_preg #(.WIDTH(6 * W), .ON(IN_CUT), .KEEP(1)) u_in (.clk(clk), .en(en), .d({a, b}), .q({ai, bi}));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_px (.clk(clk), .en(en), .a(ai[0 +: W]), .b(bi[0 +: W]), .rm(RM_RNE), .y(px));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_py (.clk(clk), .en(en), .a(ai[W +: W]), .b(bi[W +: W]), .rm(RM_RNE), .y(py));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUTS[0])) u_pz (.clk(clk), .en(en), .a(ai[2*W +: W]), .b(bi[2*W +: W]), .rm(RM_RNE), .y(pz));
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
