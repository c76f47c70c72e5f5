// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Floating-point multiply, rounded by rm (tni_bus.vh RM_*) in tni_fpc_round;
// FTZ/DAZ with tininess after rounding; canonical NaN.  Bit-exact with
// model/fp.py mul().  Two halves: A multiplies the significands, adds the
// exponents and settles the special operands; B normalises, rounds and packs.
// CUT = 1 puts a pipeline register (advanced by en) between them; CUT = 0 is
// combinational (clk and en unused).
module tni_fpc_mul #(
    parameter EXP_W = 8,   // exponent bits
    parameter MAN_W = 23,  // fraction bits
    parameter CUT   = 0    // 1: a register between the halves
) (
    input  wire                 clk,
    input  wire                 en,
    input  wire [EXP_W+MAN_W:0] a,
    input  wire [EXP_W+MAN_W:0] b,
    input  wire [1:0]           rm,
    output reg  [EXP_W+MAN_W:0] y
);

localparam W    = EXP_W + MAN_W + 1;
localparam P    = MAN_W + 1;
localparam EMAX = (1 << EXP_W) - 1;
localparam BIAS = (1 << (EXP_W - 1)) - 1;
localparam EW   = 16;

localparam [W-1:0] QNAN = {1'b0, {EXP_W{1'b1}}, 1'b1, {(MAN_W-1){1'b0}}};

wire             sa = a[W-1];
wire             sb = b[W-1];
wire             sy = sa ^ sb;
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
reg [2*P-1:0]       prod;
reg signed [EW-1:0] e_sum;
reg                 spec;       // a special operand decides y
reg [W-1:0]         y_spec;

always @* begin
    prod  = {1'b1, fa} * {1'b1, fb};
    e_sum = $signed({{(EW-EXP_W){1'b0}}, ea}) + $signed({{(EW-EXP_W){1'b0}}, eb}) - BIAS;
    spec  = 1'b1;
    if (a_nan || b_nan || (a_inf && b_zero) || (b_inf && a_zero))
        y_spec = QNAN;
    else if (a_inf || b_inf)
        y_spec = {sy, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    else if (a_zero || b_zero)
        y_spec = {sy, {(W-1){1'b0}}};
    else begin
        y_spec = QNAN;
        spec   = 1'b0;
    end
end

// ------------------------------------------------------ the optional register
localparam AB_W = 2 * P + EW + 1 + 2 + 1 + W;
wire [2*P-1:0]       prod_b;
wire signed [EW-1:0] e_sum_b;
wire                 sy_b, spec_b;
wire [1:0]           rm_b;
wire [W-1:0]         y_spec_b;
tni_preg #(.WIDTH(AB_W), .ON(CUT)) u_cut (.clk(clk), .en(en),
    .d({prod, e_sum, sy, rm, spec, y_spec}), .q({prod_b, e_sum_b, sy_b, rm_b, spec_b, y_spec_b}));

// ---------------------------------------------------------------- half B
reg [2*P+1:0]  norm;     // product with two spare low bits (P >= 2 safe)
reg [P-1:0]    kept;
reg            rbit, sbit;
reg signed [EW-1:0] e_res;

wire [P:0] kept_r;
wire       ovf_max;
/* verilator lint_off UNUSEDSIGNAL */
wire       unused_neg_zero;   // a product of nonzero numbers is never an exact zero
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_round #(.P(P)) u_round (.rm(rm_b), .sign(sy_b), .kept(kept), .rbit(rbit), .sbit(sbit),
                                .rounded(kept_r), .ovf_max(ovf_max), .neg_zero(unused_neg_zero));

always @* begin
    norm = prod_b[2*P-1] ? {prod_b, 2'b00} : {prod_b[2*P-2:0], 3'b000};
    kept = norm[2*P+1:P+2];
    rbit = norm[P+1];
    sbit = |norm[P:0];
    e_res  = e_sum_b + prod_b[2*P-1] + kept_r[P];

    if (spec_b) begin
        y = y_spec_b;
    end else if (e_res <= 0) begin
        y = {sy_b, {(W-1){1'b0}}};
    end else if (e_res >= EMAX) begin
        if (ovf_max)
            y = {sy_b, {(EXP_W-1){1'b1}}, 1'b0, {MAN_W{1'b1}}};
        else
            y = {sy_b, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
    end else begin
        y = {sy_b, e_res[EXP_W-1:0], kept_r[MAN_W-1:0]};
    end
end

endmodule

`resetall
