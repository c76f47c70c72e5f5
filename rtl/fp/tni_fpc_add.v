// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point add/subtract.  y = a + (sub ? -b : b), rounded by rm (tni_bus.vh
// RM_*) in tni_fpc_round.  FTZ/DAZ with tininess after rounding, canonical NaN;
// the rules of docs/numerics.md, bit-exact with model/fp.py.  Alignment keeps
// guard, round and sticky bits (enough for every mode).
// Two halves: A orders, aligns and adds the significands and settles the special
// operands; B normalises, rounds and packs.  CUT = 1 puts a pipeline register
// (advanced by en) between them, so y follows a and b by one cycle; CUT = 0 is
// combinational (clk and en unused).
module tni_fpc_add #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter CUT   = 0    // 1: a register between the halves
) (
    input  wire                 clk,
    input  wire                 en,
    input  wire [EXP_W+MAN_W:0] a,
    input  wire [EXP_W+MAN_W:0] b,
    input  wire                 sub,
    input  wire [1:0]           rm,
    output reg  [EXP_W+MAN_W:0] y
);

localparam W    = EXP_W + MAN_W + 1;
localparam P    = MAN_W + 1;
localparam EMAX = (1 << EXP_W) - 1;   // all-ones exponent
localparam SX   = P + 4;              // sum width: carry, P bits, guard, round, sticky
localparam EW   = 16;                 // signed exponent arithmetic, wide enough for any format

`include "tni_layout.vh"
`include "tni_bus.vh"   // RM_* rounding modes

localparam [W-1:0] QNAN = {1'b0, {EXP_W{1'b1}}, 1'b1, {(MAN_W-1){1'b0}}};

function [7:0] clz_sx;
    input [SX-1:0] val;
    integer i;
    begin
        clz_sx = SX[7:0];
        for (i = 0; i < SX; i = i + 1)
            if (val[i]) clz_sx = SX[7:0] - 8'd1 - i[7:0];
    end
endfunction

wire             sa = a[W-1];
wire             sb = b[W-1] ^ sub;
wire [EXP_W-1:0] ea = a[W-2:MAN_W];
wire [EXP_W-1:0] eb = b[W-2:MAN_W];
wire [MAN_W-1:0] fa = a[MAN_W-1:0];
wire [MAN_W-1:0] fb = b[MAN_W-1:0];
wire a_zero = ea == 0;
wire b_zero = eb == 0;
wire a_inf  = ea == EMAX && fa == 0;
wire b_inf  = eb == EMAX && fb == 0;
wire a_nan  = ea == EMAX && fa != 0;
wire b_nan  = eb == EMAX && fb != 0;

// ---------------------------------------------------------------- half A
// order by magnitude: l is the larger operand
wire             swap = {eb, fb} > {ea, fa};
wire             sl   = swap ? sb : sa;
wire             ss   = swap ? sa : sb;
wire [EXP_W-1:0] el   = swap ? eb : ea;
wire [P-1:0]     ml   = {1'b1, swap ? fb : fa};
wire [P-1:0]     ms   = {1'b1, swap ? fa : fb};
// the exponent difference both ways, beside the compare rather than after it
wire [EXP_W-1:0] d_ab = ea - eb;
wire [EXP_W-1:0] d_ba = eb - ea;
wire [EXP_W-1:0] d    = swap ? d_ba : d_ab;

reg [SX-2:0]    big, small_full, small_sh, shmask;
reg             sticky, eff_sub;
reg [SX-1:0]    sum;
reg             spec;           // a special operand decides y
reg [W-1:0]     y_spec;

always @* begin
    eff_sub    = sl ^ ss;
    big        = {ml, 3'b000};
    small_full = {ms, 3'b000};
    shmask     = ~({(SX-1){1'b1}} << d);
    sticky     = |(small_full & shmask);
    small_sh   = (small_full >> d) | {{(SX-2){1'b0}}, sticky};
    sum        = eff_sub ? ({1'b0, big} - {1'b0, small_sh}) : ({1'b0, big} + {1'b0, small_sh});

    spec   = 1'b1;
    y_spec = QNAN;
    if (a_nan || b_nan || (a_inf && b_inf && sa != sb)) begin
        y_spec = QNAN;
    end else if (a_inf) begin
        y_spec = {sa, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    end else if (b_inf) begin
        y_spec = {sb, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    end else if (a_zero && b_zero) begin
        // (-0)+(-0) = -0; in RDN any zero sum with a -0 is -0
        y_spec = {rm == RM_RDN ? (sa | sb) : (sa & sb), {(W-1){1'b0}}};
    end else if (a_zero) begin
        y_spec = {sb, eb, fb};
    end else if (b_zero) begin
        y_spec = {sa, ea, fa};
    end else begin
        spec = 1'b0;
    end
end

// ------------------------------------------------------ the optional register
localparam AB_W = SX + EXP_W + 1 + 2 + 1 + W;
wire [SX-1:0]    sum_b;
wire [EXP_W-1:0] el_b;
wire             sl_b, spec_b;
wire [1:0]       rm_b;
wire [W-1:0]     y_spec_b;
tni_preg #(.WIDTH(AB_W), .ON(CUT)) u_cut (.clk(clk), .en(en),
    .d({sum, el, sl, rm, spec, y_spec}), .q({sum_b, el_b, sl_b, rm_b, spec_b, y_spec_b}));

// ---------------------------------------------------------------- half B
reg [SX-1:0]    norm;
reg [P-1:0]     kept;
reg             rbit, sbit;
reg signed [EW-1:0] e_res;
reg [7:0]       lz;

wire [P:0] kept_r;
wire       ovf_max, neg_zero;
tni_fpc_round #(.P(P)) u_round (.rm(rm_b), .sign(sl_b), .kept(kept), .rbit(rbit), .sbit(sbit),
                                .rounded(kept_r), .ovf_max(ovf_max), .neg_zero(neg_zero));

always @* begin
    lz     = clz_sx(sum_b);
    norm   = sum_b << lz;
    kept   = norm[SX-1:4];
    rbit   = norm[3];
    sbit   = |norm[2:0];
    e_res  = $signed({{(EW-EXP_W){1'b0}}, el_b}) - $signed({{(EW-8){1'b0}}, lz})
             + $signed({{(EW-1){1'b0}}, kept_r[P]}) + 16'sd1;

    if (spec_b) begin
        y = y_spec_b;
    end else if (sum_b == 0) begin
        y = {neg_zero, {(W-1){1'b0}}};          // exact cancellation
    end else if (e_res <= 0) begin
        y = {sl_b, {(W-1){1'b0}}};              // FTZ after rounding
    end else if (e_res >= EMAX) begin
        // overflow: inf, or the largest finite value when rounding toward zero
        if (ovf_max)
            y = {sl_b, {(EXP_W-1){1'b1}}, 1'b0, {MAN_W{1'b1}}};
        else
            y = {sl_b, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    end else begin
        y = {sl_b, e_res[EXP_W-1:0], kept_r[MAN_W-1:0]};  // a carry leaves the fraction 0
    end
end

endmodule

`resetall
