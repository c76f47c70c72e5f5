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
    // only the exponent fields of origin and direction matter here
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_org,
    input  wire [3*(EXP_W+MAN_W+1)-1:0] s_dir,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [EXP_W+MAN_W:0]         s_tmin,
    input  wire [EXP_W+MAN_W:0]         s_tmax,
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire                         m_ray_ok,
    output wire                         m_valid,
    input  wire                         m_ready
);

localparam W = EXP_W + MAN_W + 1;

// exponent fields of the ray's components
wire [EXP_W-1:0] eo0 = s_org[MAN_W +: EXP_W], eo1 = s_org[W + MAN_W +: EXP_W], eo2 = s_org[2*W + MAN_W +: EXP_W];
wire [EXP_W-1:0] ed0 = s_dir[MAN_W +: EXP_W], ed1 = s_dir[W + MAN_W +: EXP_W], ed2 = s_dir[2*W + MAN_W +: EXP_W];
wire [EXP_W-1:0] etn = s_tmin[MAN_W +: EXP_W];

wire tmax_nan = (&s_tmax[W-2:MAN_W]) && (s_tmax[MAN_W-1:0] != 0);
wire ordered;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_le (.a(s_tmin), .b(s_tmax), .le(ordered), .lt(unused_lt));

// finite: exponent not all ones; nonzero: exponent not 0 (subnormals read as zero)
wire ok = !(&eo0) && !(&eo1) && !(&eo2) && !(&ed0) && !(&ed1) && !(&ed2)
       && ((|ed0) || (|ed1) || (|ed2)) && !(&etn) && !tmax_nan && ordered;

tni_pipe #(.WIDTH(1), .STAGES(STAGES)) u_pipe (
    .clk(clk), .rst(rst),
    .s_data(ok), .s_valid(s_valid), .s_ready(s_ready),
    .m_data(m_ray_ok), .m_valid(m_valid), .m_ready(m_ready)
);

endmodule

`resetall
