// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Ray validity (ROBUSTNESS B9), as a valid/ready stream unit: a ray is traced
// only if origin and direction are finite, the direction is not the zero vector,
// tmin is finite, tmax is not NaN (+inf allowed) and tmin <= tmax.  The TRV
// answers any other ray with a miss after one pass.  Bit-exact with
// model/geometry.py ray_valid().
module tni_ray_valid #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter STAGES = 1    // pipeline register stages
) (
    input  wire                         clk,
    input  wire                         rst,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_dir,
    input  wire [EXP_W+MAN_W:0]         s_tmin,
    input  wire [EXP_W+MAN_W:0]         s_tmax,
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire                         m_ray_ok,
    output wire                         m_valid,
    input  wire                         m_ready
);

wire ok;
tni_ray_valid_c #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_core (
    .org(s_org), .dir(s_dir), .tmin(s_tmin), .tmax(s_tmax), .ok(ok));

/* verilator lint_off UNUSEDSIGNAL */
wire unused_en;   // the core has no registers of its own
/* verilator lint_on UNUSEDSIGNAL */
tni_pipe #(.WIDTH(1), .STAGES(STAGES)) u_pipe (
    .clk(clk), .rst(rst), .en(unused_en),
    .s_data(ok), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_ray_ok), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
