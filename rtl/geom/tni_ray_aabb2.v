// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Dual ray-AABB unit of the two-AABB TRV: one ray against both child boxes of a
// two-BVH node per cycle, fully pipelined.  Outputs both hit bits and both entry
// distances.  Vectors are packed x | y << W | z << 2W.
module tni_ray_aabb2 #(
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
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_lmin,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_lmax,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_rmin,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_rmax,
    input  wire [USER_W-1:0]            s_user,
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire                         m_hit_l,
    output wire                         m_hit_r,
    output wire [EXP_W+MAN_W:0]         m_entry_l,
    output wire [EXP_W+MAN_W:0]         m_entry_r,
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

wire         hl, hr;
wire [W-1:0] el, er;

tni_ray_box_c #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS), .CUTS(CUTS)) u_left (
    .clk(clk), .en(en), .org_min(s_org_min), .org_max(s_org_max), .inv(s_inv), .tmin(s_tmin), .tmax(s_tmax), .bmin(s_lmin), .bmax(s_lmax),
    .hit(hl), .entry(el));
tni_ray_box_c #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS), .CUTS(CUTS)) u_right (
    .clk(clk), .en(en), .org_min(s_org_min), .org_max(s_org_max), .inv(s_inv), .tmin(s_tmin), .tmax(s_tmax), .bmin(s_rmin), .bmax(s_rmax),
    .hit(hr), .entry(er));

tni_pipe #(.WIDTH(USER_W + 2 * W + 2), .STAGES(STAGES - LAT), .LAT(LAT)) u_pipe (
    .clk(clk), .rst(rst), .en(en),
    .s_data({user_d, hl, hr, el, er}), .s_valid(s_valid), .s_ready(s_ready),
    .m_data({m_user, m_hit_l, m_hit_r, m_entry_l, m_entry_r}), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
