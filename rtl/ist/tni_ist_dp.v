// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// IST datapath: one ray-triangle test per cycle, fully pipelined, with the
// closest-hit / any-hit acceptance against the ray's current state:
// accept = ok && t >= tmin && (has_hit && !any_hit ? t < tmax : t <= tmax).
// TRI_TEST selects Moller-Trumbore (0) or the watertight test (1).
module tni_ist_dp #(
    parameter EXP_W    = 8,   // exponent bits
    parameter MAN_W    = 23,  // fraction bits
    parameter TRI_TEST = 0,   // 0 Moller-Trumbore, 1 watertight
    parameter STAGES   = `TNI_IST_STAGES(TRI_TEST),   // pipeline register stages
    parameter USER_W   = 1    // sideband bits carried alongside, in order
) (
    input  wire                         clk,
    input  wire                         rst,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_dir,
    input  wire [5:0]                   s_k,       // {kz, ky, kx}
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_shear,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_v0,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_v1,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_v2,
    input  wire [EXP_W+MAN_W:0]         s_tmin,
    input  wire [EXP_W+MAN_W:0]         s_tmax,
    input  wire                         s_has_hit,
    input  wire                         s_any_hit,
    input  wire [USER_W-1:0]            s_user,
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire                         m_ok,
    output wire                         m_accept,
    output wire [EXP_W+MAN_W:0]         m_t,
    output wire [EXP_W+MAN_W:0]         m_u,
    output wire [EXP_W+MAN_W:0]         m_v,
    output wire [USER_W-1:0]            m_user,
    output wire                         m_valid,
    input  wire                         m_ready
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_stages.vh"
// STAGES - 1 registers placed on the test's segments (tni_ist_cuts), the last
// one at the output; whatever the test cannot use also goes to the output
localparam [63:0]  CUTS = tni_ist_cuts(TRI_TEST, MAN_W, STAGES);
localparam integer LAT  = tni_span(CUTS, 0, 63);

wire         ok;
wire [W-1:0] t, u, v;
wire         en;    // the pipeline advances

generate
if (TRI_TEST == 0) begin : g_mt
    // the watertight constants are not used by Moller-Trumbore
    /* verilator lint_off UNUSEDSIGNAL */
    wire [3*W+5:0] unused_wt = {s_k, s_shear};
    /* verilator lint_on UNUSEDSIGNAL */
    tni_tri_mt_c #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUTS(CUTS)) u_tri (
        .clk(clk), .en(en), .org(s_org), .dir(s_dir), .v0(s_v0), .v1(s_v1), .v2(s_v2), .ok(ok), .t(t), .u(u), .v(v));
end else begin : g_wt
    /* verilator lint_off UNUSEDSIGNAL */
    wire [3*W-1:0] unused_dir = s_dir;
    /* verilator lint_on UNUSEDSIGNAL */
    tni_tri_wt_c #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUTS(CUTS)) u_tri (
        .clk(clk), .en(en), .org(s_org), .k(s_k), .shear(s_shear), .v0(s_v0), .v1(s_v1), .v2(s_v2),
        .ok(ok), .t(t), .u(u), .v(v));
end
endgenerate

// the ray's state waits beside the test
wire [W-1:0]      tmin_d, tmax_d;
wire              has_d, any_d;
wire [USER_W-1:0] user_d;
tni_preg #(.WIDTH(2 * W + 2 + USER_W), .ON(LAT != 0), .N(LAT)) u_dray (.clk(clk), .en(en),
    .d({s_tmin, s_tmax, s_has_hit, s_any_hit, s_user}), .q({tmin_d, tmax_d, has_d, any_d, user_d}));

wire ge_min, le_max, lt_max;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmin (.a(tmin_d), .b(t), .le(ge_min), .lt(unused_lt));
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_cmax (.a(t), .b(tmax_d), .le(le_max), .lt(lt_max));
wire accept = ok && ge_min && ((has_d && !any_d) ? lt_max : le_max);

tni_pipe #(.WIDTH(USER_W + 3 * W + 2), .STAGES(STAGES - LAT), .LAT(LAT)) u_pipe (
    .clk(clk), .rst(rst), .en(en),
    .s_data({user_d, ok, accept, t, u, v}), .s_valid(s_valid), .s_ready(s_ready),
    .m_data({m_user, m_ok, m_accept, m_t, m_u, m_v}), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
