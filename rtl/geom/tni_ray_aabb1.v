// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Single ray-AABB unit of the single-pipeline baseline: the same slab datapath
// as tni_ray_aabb2, one box per cycle, fully pipelined.
module tni_ray_aabb1 #(
    parameter EXP_W    = 8,   // exponent bits
    parameter MAN_W    = 23,  // fraction bits
    parameter DIRECTED = 1,   // box rounding: 1 directed (conservative), 0 RNE
    parameter BOX_ULPS = 2,   // interval widening in ulps
    parameter STAGES   = 2,   // pipeline register stages
    parameter USER_W   = 1    // sideband bits carried alongside, in order
) (
    input  wire                         clk,
    input  wire                         rst,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_inv,
    input  wire [EXP_W+MAN_W:0]         s_tmin,
    input  wire [EXP_W+MAN_W:0]         s_tmax,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_bmin,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_bmax,
    input  wire [USER_W-1:0]            s_user,
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire                         m_hit,
    output wire [EXP_W+MAN_W:0]         m_entry,
    output wire [USER_W-1:0]            m_user,
    output wire                         m_valid,
    input  wire                         m_ready
);

localparam W = EXP_W + MAN_W + 1;

wire         h;
wire [W-1:0] e;

tni_ray_box_c #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS)) u_box (
    .org(s_org), .inv(s_inv), .tmin(s_tmin), .tmax(s_tmax), .bmin(s_bmin), .bmax(s_bmax),
    .hit(h), .entry(e));

tni_pipe #(.WIDTH(USER_W + W + 1), .STAGES(STAGES)) u_pipe (
    .clk(clk), .rst(rst),
    .s_data({s_user, h, e}), .s_valid(s_valid), .s_ready(s_ready),
    .m_data({m_user, m_hit, m_entry}), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
