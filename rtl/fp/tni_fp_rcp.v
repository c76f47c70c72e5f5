// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point reciprocal, RNE (tni_fpc_rcp) as a valid/ready stream unit: the combinational core, then STAGES register
// stages and a skid buffer (tni_pipe).  Accepts one operation per cycle.
module tni_fp_rcp #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter STAGES = 1    // pipeline register stages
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

wire [W-1:0] y;
tni_fpc_rcp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_core (.x(s_x), .y(y));

/* verilator lint_off UNUSEDSIGNAL */
wire unused_en;   // the core has no registers of its own
/* verilator lint_on UNUSEDSIGNAL */
tni_pipe #(.WIDTH(W), .STAGES(STAGES)) u_pipe (
    .clk(clk), .rst(rst), .en(unused_en),
    .s_data(y), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_y), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
