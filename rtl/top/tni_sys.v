// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// The T&I system: N_CORE T&I units (tni_top, each with its own TRVs, ISTs and
// L1s) sharing an L2 (tni_l2) in front of one memory port (issue 15).
//
//   s_ray[c] ─► core c ─┬─► hit arbiter ─► m_hit
//                       └─► memory-port arbiter (tni_mem_arb) ─► L2 ─► mem_*
//
// Each core has a ray port of its own: the ray source in front of it (the bench)
// takes the next block of rays (four tiles') whenever the core has sent its last
// (tb/tni/policy.py CORE_BLOCK), so that a busy core never holds up another's
// rays.  Hits of all cores leave through one port, round robin; ray ids are the
// frame's.  Counters: the cores' summed (tni_bus.vh CT_*), and the L2's hits and
// misses.  Every parameter of tni_top is every core's.
module tni_sys #(
    parameter N_CORE      = 4,
    parameter ARCH        = 0,
    parameter EXP_W       = 8,
    parameter MAN_W       = 23,
    parameter BOX_EXP_W   = EXP_W,
    parameter BOX_MAN_W   = MAN_W,
    parameter N_TRV       = 4,
    parameter N_IST       = 1,
    parameter STACK_DEPTH = 8,
    parameter SLOTS       = 128,
    parameter TRI_TEST    = 0,
    parameter DIRECTED    = 1,
    parameter BOX_ULPS    = 2,
    parameter BOX_STAGES  = `TNI_BOX_STAGES,
    parameter IST_STAGES  = `TNI_IST_STAGES(TRI_TEST),
    parameter L1T_SETS    = 64,
    parameter L1T_WAYS    = 4,
    parameter L1T_OOO     = 0,
    parameter L1I_SETS    = 128,
    parameter L1I_WAYS    = 4,
    parameter LINE_RECS   = 1,
    parameter L1_PEND     = 128,
    parameter L1_MSHR     = 32,
    parameter IST_JOBQ    = 32,
    parameter IST_LANES   = 1,
    parameter MEM_IST_FIRST = `TNI_MEM_IST_FIRST,
    parameter RAY_BLOCK   = `TNI_RAY_BLOCK,
    parameter RAY_SPILL_DIV = `TNI_RAY_SPILL_DIV,
    parameter PACKED      = 0,
    parameter QUANT       = 0,
    parameter L2_BANKS    = 2,    // the shared L2: banks x sets x ways x line
    parameter L2_SETS     = 512,
    parameter L2_WAYS     = 8,
    parameter L2_PEND     = 256,  // requests in flight per bank
    parameter L2_MSHR     = 64,   // outstanding misses per bank
    parameter STALL_SEED  = 0
) (
    input  wire                          clk,
    input  wire                          rst,
    input  wire [31:0]                   cfg_two_base,
    input  wire [31:0]                   cfg_classic_base,
    input  wire [31:0]                   cfg_tri_base,
    input  wire [N_CORE*RAY_BITS-1:0]    s_ray,
    input  wire [N_CORE-1:0]             s_ray_valid,
    output wire [N_CORE-1:0]             s_ray_ready,
    output wire [HIT_BITS-1:0]           m_hit,
    output wire                          m_hit_valid,
    input  wire                          m_hit_ready,
    output wire [31:0]                   mem_req_addr,
    output wire                          mem_req_valid,
    input  wire                          mem_req_ready,
    input  wire [LINE_BITS-1:0]          mem_rsp_data,
    input  wire                          mem_rsp_valid,
    output wire                          mem_rsp_ready,
    output wire [N_CORE*2*N_TRV*TR_BITS-1:0] tr_data,   // core c's tni_top tr_data, c = 0 first
    output wire [N_CORE*2*N_TRV-1:0]     tr_valid,
    output wire [N_CNT*32-1:0]           counters,
    output wire [31:0]                   l2_hits,
    output wire [31:0]                   l2_misses
);

localparam W  = EXP_W + MAN_W + 1;
localparam BW = BOX_EXP_W + BOX_MAN_W + 1;
localparam LINE_BITS = 512 * LINE_RECS;
localparam CI = N_CORE > 1 ? $clog2(N_CORE) : 1;
// the lines one core may have in flight: an L1 per TRV and IST lane, L1_MSHR misses each
localparam CORE_OUTST = (N_TRV + N_IST * IST_LANES) * L1_MSHR;
localparam OUTST = 1 << $clog2(N_CORE * CORE_OUTST);

`include "tni_layout.vh"
`include "tni_bus.vh"
`include "tni_bus_ray.vh"

generate
if (N_CORE < 1) begin : g_bad_n_core
    tni_sys_N_CORE_must_be_at_least_1 u_error ();
end
endgenerate

// ------------------------------------------------------------------- reset
// registered once here (each core registers its own copy again)
wire rst_q;
tni_preg #(.WIDTH(1), .KEEP(1)) u_rst (.clk(clk), .en(1'b1), .d(rst), .q(rst_q));

// ------------------------------------------------------------------- cores
wire [N_CORE*HIT_BITS-1:0]  c_hit;
wire [N_CORE-1:0]           c_hit_valid, c_hit_ready;
wire [N_CORE*32-1:0]        c_req_addr;
wire [N_CORE-1:0]           c_req_valid, c_req_ready, c_rsp_valid, c_rsp_ready;
wire [LINE_BITS-1:0]        c_rsp_data;
wire [N_CORE*N_CNT*32-1:0]  c_cnt;
genvar g;
generate
for (g = 0; g < N_CORE; g = g + 1) begin : g_core
    tni_top #(.ARCH(ARCH), .EXP_W(EXP_W), .MAN_W(MAN_W), .BOX_EXP_W(BOX_EXP_W), .BOX_MAN_W(BOX_MAN_W),
              .N_TRV(N_TRV), .N_IST(N_IST), .STACK_DEPTH(STACK_DEPTH), .SLOTS(SLOTS), .TRI_TEST(TRI_TEST),
              .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS), .BOX_STAGES(BOX_STAGES), .IST_STAGES(IST_STAGES),
              .L1T_SETS(L1T_SETS), .L1T_WAYS(L1T_WAYS), .L1T_OOO(L1T_OOO), .L1I_SETS(L1I_SETS), .L1I_WAYS(L1I_WAYS),
              .LINE_RECS(LINE_RECS), .L1_PEND(L1_PEND), .L1_MSHR(L1_MSHR), .IST_JOBQ(IST_JOBQ), .IST_LANES(IST_LANES),
              .MEM_OUTST(1 << $clog2(CORE_OUTST)), .MEM_IST_FIRST(MEM_IST_FIRST),
              .RAY_BLOCK(RAY_BLOCK), .RAY_SPILL_DIV(RAY_SPILL_DIV),
              .PACKED(PACKED), .QUANT(QUANT), .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + 97 * g)) u_core (
        .clk(clk), .rst(rst_q),
        .cfg_two_base(cfg_two_base), .cfg_classic_base(cfg_classic_base), .cfg_tri_base(cfg_tri_base),
        .s_ray(s_ray[g*RAY_BITS +: RAY_BITS]), .s_ray_valid(s_ray_valid[g]), .s_ray_ready(s_ray_ready[g]),
        .m_hit(c_hit[g*HIT_BITS +: HIT_BITS]), .m_hit_valid(c_hit_valid[g]), .m_hit_ready(c_hit_ready[g]),
        .mem_req_addr(c_req_addr[g*32 +: 32]), .mem_req_valid(c_req_valid[g]), .mem_req_ready(c_req_ready[g]),
        .mem_rsp_data(c_rsp_data), .mem_rsp_valid(c_rsp_valid[g]), .mem_rsp_ready(c_rsp_ready[g]),
        .tr_data(tr_data[g*2*N_TRV*TR_BITS +: 2*N_TRV*TR_BITS]), .tr_valid(tr_valid[g*2*N_TRV +: 2*N_TRV]),
        .counters(c_cnt[g*N_CNT*32 +: N_CNT*32]));
end
endgenerate

// ---------------------------------------------------------------- hits
/* verilator lint_off UNUSEDSIGNAL */
wire [CI-1:0] unused_hit_idx;
/* verilator lint_on UNUSEDSIGNAL */
tni_arb #(.N(N_CORE), .WIDTH(HIT_BITS)) u_hit_arb (
    .clk(clk), .rst(rst_q), .s_data(c_hit), .s_valid(c_hit_valid), .s_ready(c_hit_ready),
    .m_data(m_hit), .m_index(unused_hit_idx), .m_valid(m_hit_valid), .m_ready(m_hit_ready));

// -------------------------------------------------------------- memory
wire [31:0]          l2_req_addr;
wire                 l2_req_valid, l2_req_ready, l2_rsp_valid, l2_rsp_ready;
wire [LINE_BITS-1:0] l2_rsp_data;
tni_mem_arb #(.N(N_CORE), .ADDR_W(32), .LINE_BITS(LINE_BITS), .OUTST(OUTST)) u_core_arb (
    .clk(clk), .rst(rst_q),
    .s_req_addr(c_req_addr), .s_req_valid(c_req_valid), .s_req_ready(c_req_ready),
    .s_rsp_data(c_rsp_data), .s_rsp_valid(c_rsp_valid), .s_rsp_ready(c_rsp_ready),
    .m_req_addr(l2_req_addr), .m_req_valid(l2_req_valid), .m_req_ready(l2_req_ready),
    .m_rsp_data(l2_rsp_data), .m_rsp_valid(l2_rsp_valid), .m_rsp_ready(l2_rsp_ready));

tni_l2 #(.ADDR_W(32), .LINE_BITS(LINE_BITS), .BANKS(L2_BANKS), .SETS(L2_SETS), .WAYS(L2_WAYS),
         .PEND(L2_PEND), .MSHR(L2_MSHR), .OUTST(OUTST), .STALL_SEED(STALL_SEED)) u_l2 (
    .clk(clk), .rst(rst_q),
    .s_req_addr(l2_req_addr), .s_req_valid(l2_req_valid), .s_req_ready(l2_req_ready),
    .s_rsp_data(l2_rsp_data), .s_rsp_valid(l2_rsp_valid), .s_rsp_ready(l2_rsp_ready),
    .mem_req_addr(mem_req_addr), .mem_req_valid(mem_req_valid), .mem_req_ready(mem_req_ready),
    .mem_rsp_data(mem_rsp_data), .mem_rsp_valid(mem_rsp_valid), .mem_rsp_ready(mem_rsp_ready),
    .cnt_hits(l2_hits), .cnt_misses(l2_misses));

// ------------------------------------------------------------- counters
reg [32*N_CNT-1:0] sum;
integer ci, cu;
always @* begin
    sum = {32*N_CNT{1'b0}};
    for (cu = 0; cu < N_CORE; cu = cu + 1)
        for (ci = 0; ci < N_CNT; ci = ci + 1)
            sum[ci*32 +: 32] = sum[ci*32 +: 32] + c_cnt[(cu*N_CNT + ci)*32 +: 32];
end
assign counters = sum;

endmodule

`resetall
