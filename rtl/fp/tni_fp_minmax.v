// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point compare, minNum and maxNum (tni_fpc_cmp) as a valid/ready stream unit: the combinational core, then STAGES register
// stages and a skid buffer (tni_pipe).  Accepts one operation per cycle.
module tni_fp_minmax #(
    parameter EXP_W  = 8,   // exponent bits
    parameter MAN_W  = 23,  // fraction bits
    parameter STAGES = 1    // pipeline register stages
) (
    input  wire                 clk,
    input  wire                 rst,
    input  wire [EXP_W+MAN_W:0] s_a,
    input  wire [EXP_W+MAN_W:0] s_b,
    input  wire                 s_valid,
    output wire                 s_ready,
    output wire [EXP_W+MAN_W:0] m_min,
    output wire [EXP_W+MAN_W:0] m_max,
    output wire                 m_lt,    // a < b
    output wire                 m_le,    // a <= b
    output wire                 m_valid,
    input  wire                 m_ready
);

localparam W = EXP_W + MAN_W + 1;

wire [W-1:0] mn, mx;
wire         lt, le;
tni_fpc_cmp #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_core (.a(s_a), .b(s_b), .lt(lt), .le(le), .min_ab(mn), .max_ab(mx));

/* verilator lint_off UNUSEDSIGNAL */
wire unused_en;   // the core has no registers of its own
/* verilator lint_on UNUSEDSIGNAL */
tni_pipe #(.WIDTH(2*W+2), .STAGES(STAGES)) u_pipe (
    .clk(clk), .rst(rst), .en(unused_en),
    .s_data({mn, mx, lt, le}), .s_valid(s_valid), .s_ready(s_ready),
    .m_data({m_min, m_max, m_lt, m_le}), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
