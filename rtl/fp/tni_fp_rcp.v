// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point reciprocal, RNE (tni_fpc_rcp) as a valid/ready stream unit: STAGES register
// stages and a skid buffer (tni_pipe).  Accepts one operation per cycle.
module tni_fp_rcp #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter STAGES = 9    // pipeline register stages (9: 500 MHz on Nangate45, make timing)
) (
    input  wire                 clk,
    input  wire                 rst,
    input  wire [EXP_W+MAN_W:0] s_x,
    input  wire                 s_valid,
    output wire                 s_ready,
    output wire [EXP_W+MAN_W:0] m_y,
    output wire                 m_valid,
    input  wire                 m_ready
);

localparam W = EXP_W + MAN_W + 1;
`include "tni_stages.vh"
// STAGES - 1 registers spread over the quotient bits (tni_rcp_cuts), the last at the output
localparam [31:0]  CUTS = tni_rcp_cuts(MAN_W, STAGES);
localparam integer LAT  = tni_ncuts(CUTS);

wire [W-1:0] y;
wire         en;
tni_fpc_rcp #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUTS(CUTS)) u_core (.clk(clk), .en(en), .x(s_x), .y(y));

tni_pipe #(.WIDTH(W), .STAGES(STAGES - LAT), .LAT(LAT)) u_pipe (
    .clk(clk), .rst(rst), .en(en),
    .s_data(y), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_y), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
