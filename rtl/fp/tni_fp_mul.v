// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point multiply (tni_fpc_mul) as a valid/ready stream unit: the core, STAGES
// register stages (the first inside the core when STAGES >= 2, tni_fpc_*'s CUT) and
// a skid buffer (tni_pipe).  Accepts one operation per cycle.
module tni_fp_mul #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter STAGES = 2    // pipeline register stages (2: 500 MHz on Nangate45, make timing)
) (
    input  wire                 clk,
    input  wire                 rst,
    input  wire [EXP_W+MAN_W:0] s_a,
    input  wire [EXP_W+MAN_W:0] s_b,
    input  wire [1:0]           s_rm,    // 0 RNE, 1 RTZ, 2 RDN, 3 RUP
    input  wire                 s_valid,
    output wire                 s_ready,
    output wire [EXP_W+MAN_W:0] m_y,
    output wire                 m_valid,
    input  wire                 m_ready
);

localparam W = EXP_W + MAN_W + 1;

// STAGES >= 2 puts the first register inside the core, between its halves
localparam CUT = STAGES >= 2 ? 1 : 0;

wire [W-1:0] y;
wire         en;
tni_fpc_mul #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(CUT)) u_core (.clk(clk), .en(en), .a(s_a), .b(s_b), .rm(s_rm), .y(y));

tni_pipe #(.WIDTH(W), .STAGES(STAGES - CUT), .LAT(CUT)) u_pipe (
    .clk(clk), .rst(rst),
    .s_data(y), .s_valid(s_valid), .s_ready(s_ready), .en(en),
    .m_data(m_y), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
