// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Single ray-AABB unit of the single-pipeline baseline: the same slab datapath
// as tni_ray_aabb2, one box per cycle, fully pipelined.
module tni_ray_aabb1 #(
    parameter EXP_W    = 8,   // exponent bits
    parameter MAN_W    = 23,  // fraction bits
    parameter DIRECTED = 1,   // box rounding: 1 directed (conservative), 0 RNE
    parameter BOX_ULPS = 2,   // interval widening in ulps
    parameter STAGES   = `TNI_BOX_STAGES,   // pipeline register stages
    parameter USER_W   = 1    // sideband bits carried alongside, in order
) (
    input  wire                         clk,
    input  wire                         rst,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_org_min,   // the origin of the min planes
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_org_max,   // and of the max planes (tni_ray_box_c)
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
`include "tni_stages.vh"
// STAGES - 1 registers inside the box test(s), the last one at the output
localparam [5:0]   CUTS = tni_box_cuts(STAGES);
localparam integer LAT  = tni_ncuts({26'd0, CUTS});
wire en;
// the sideband waits for the box test
wire [USER_W-1:0] user_d;
tni_preg #(.WIDTH(USER_W), .ON(LAT != 0), .N(LAT)) u_duser (.clk(clk), .en(en), .d(s_user), .q(user_d));

wire         h;
wire [W-1:0] e;

tni_ray_box_c #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS), .CUTS(CUTS)) u_box (
    .clk(clk), .en(en), .org_min(s_org_min), .org_max(s_org_max), .inv(s_inv), .tmin(s_tmin), .tmax(s_tmax), .bmin(s_bmin), .bmax(s_bmax),
    .hit(h), .entry(e));

tni_pipe #(.WIDTH(USER_W + W + 1), .STAGES(STAGES - LAT), .LAT(LAT)) u_pipe (
    .clk(clk), .rst(rst), .en(en),
    .s_data({user_d, h, e}), .s_valid(s_valid), .s_ready(s_ready),
    .m_data({m_user, m_hit, m_entry}), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
