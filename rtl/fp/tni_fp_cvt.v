// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Format conversion (tni_fpc_cvt) as a valid/ready stream unit: the core, then
// STAGES register stages and a skid buffer (tni_pipe).  Accepts one value per cycle.
module tni_fp_cvt #(
    parameter EXP_W     = 8,    // input format
    parameter MAN_W     = 23,
    parameter OUT_EXP_W = 8,    // output format
    parameter OUT_MAN_W = 15,
    parameter STAGES    = 1     // pipeline register stages
) (
    input  wire                         clk,
    input  wire                         rst,
    input  wire [EXP_W+MAN_W:0]         s_x,
    input  wire [1:0]                   s_rm,    // 0 RNE, 1 RTZ, 2 RDN, 3 RUP
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire [OUT_EXP_W+OUT_MAN_W:0] m_y,
    output wire                         m_valid,
    input  wire                         m_ready
);

localparam OW = OUT_EXP_W + OUT_MAN_W + 1;

wire [OW-1:0] y;
/* verilator lint_off UNUSEDSIGNAL */   // the core has no register to advance
wire          en;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_cvt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OUT_EXP_W(OUT_EXP_W), .OUT_MAN_W(OUT_MAN_W))
    u_core (.x(s_x), .rm(s_rm), .y(y));

tni_pipe #(.WIDTH(OW), .STAGES(STAGES), .LAT(0)) u_pipe (
    .clk(clk), .rst(rst),
    .s_data(y), .s_valid(s_valid), .s_ready(s_ready), .en(en),
    .m_data(m_y), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
