// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// 3-vector helpers on packed vectors (x | y << W | z << 2W), RNE, combinational:
// OP = 0: y = a - b (per component); OP = 1: y = cross(a, b);
// OP = 2: y.x = dot(a, b) = (a.x*b.x + a.y*b.y) + a.z*b.z (y.y, y.z zero).
module tni_fpc_vec #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter OP    = 0    // 0 sub, 1 cross, 2 dot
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
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_x (.clk(clk), .en(en), .a(ax), .b(bx), .sub(1'b1), .rm(RM_RNE), .y(x));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_y (.clk(clk), .en(en), .a(ay), .b(by), .sub(1'b1), .rm(RM_RNE), .y(yy));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_z (.clk(clk), .en(en), .a(az), .b(bz), .sub(1'b1), .rm(RM_RNE), .y(z));
    assign y = {z, yy, x};
end else if (OP == 1) begin : g_cross
    // x = ay*bz - az*by, y = az*bx - ax*bz, z = ax*by - ay*bx
    wire [W-1:0] p0, p1, p2, p3, p4, p5, x, yy, z;
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_p0 (.clk(clk), .en(en), .a(ay), .b(bz), .rm(RM_RNE), .y(p0));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_p1 (.clk(clk), .en(en), .a(az), .b(by), .rm(RM_RNE), .y(p1));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_p2 (.clk(clk), .en(en), .a(az), .b(bx), .rm(RM_RNE), .y(p2));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_p3 (.clk(clk), .en(en), .a(ax), .b(bz), .rm(RM_RNE), .y(p3));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_p4 (.clk(clk), .en(en), .a(ax), .b(by), .rm(RM_RNE), .y(p4));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_p5 (.clk(clk), .en(en), .a(ay), .b(bx), .rm(RM_RNE), .y(p5));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_x (.clk(clk), .en(en), .a(p0), .b(p1), .sub(1'b1), .rm(RM_RNE), .y(x));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_y (.clk(clk), .en(en), .a(p2), .b(p3), .sub(1'b1), .rm(RM_RNE), .y(yy));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_z (.clk(clk), .en(en), .a(p4), .b(p5), .sub(1'b1), .rm(RM_RNE), .y(z));
    assign y = {z, yy, x};
end else begin : g_dot
    wire [W-1:0] px, py, pz, sxy, d;
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_px (.clk(clk), .en(en), .a(ax), .b(bx), .rm(RM_RNE), .y(px));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_py (.clk(clk), .en(en), .a(ay), .b(by), .rm(RM_RNE), .y(py));
    tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_pz (.clk(clk), .en(en), .a(az), .b(bz), .rm(RM_RNE), .y(pz));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s0 (.clk(clk), .en(en), .a(px), .b(py), .sub(1'b0), .rm(RM_RNE), .y(sxy));
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_s1 (.clk(clk), .en(en), .a(sxy), .b(pz), .sub(1'b0), .rm(RM_RNE), .y(d));
    assign y = {{(2*W){1'b0}}, d};
end
endgenerate

endmodule

`resetall
