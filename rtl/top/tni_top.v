// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// T&I unit: N_TRV traversal units and N_IST intersection units, an L1 per unit,
// one memory port (DESIGN sections 1 and 6).  ARCH picks the traversal unit:
// 0 the two-AABB TRV (tni_trv with tni_step_two, 64-byte two-BVH nodes), 1 the
// lean single-pipeline baseline (tni_step_single, 32-byte classic nodes, two per
// cache line), 2 the paper-style single pipeline (tni_step_paper, the same
// nodes); everything else is the same in every build.
//
//   s_ray ─► distributor ─► TRV[i] ─► job arbiter ─► IST[k] ─► result router ─► TRV[i]
//                              └──► hit arbiter ─► m_hit
//   L1 (nodes) per TRV, L1 (triangles) per IST lane ─► memory-port arbiter ─► mem_*
//
// Counters (32 bits each, summed over units): the CT_* indices of tni_bus.vh
// (generated from model/buses.py COUNTERS).
module tni_top #(
    parameter ARCH        = 0,    // 0 two-AABB, 1 single pipeline, 2 paper-style single
    parameter EXP_W       = 8,    // triangle format: vertices, the IST, rays and hits
    parameter MAN_W       = 23,
    parameter BOX_EXP_W   = EXP_W,   // box format: node boxes, the ray-AABB tests
    parameter BOX_MAN_W   = MAN_W,
    parameter N_TRV       = 4,    // traversal units
    parameter N_IST       = 1,    // intersection units
    parameter STACK_DEPTH = 8,    // short-stack entries per ray
    parameter SLOTS       = 128,  // rays in flight per TRV (power of two)
    parameter TRI_TEST    = 0,    // 0 Moller-Trumbore, 1 watertight
    parameter DIRECTED    = 1,    // box rounding: 1 directed, 0 RNE
    parameter BOX_ULPS    = 2,
    parameter BOX_STAGES  = `TNI_BOX_STAGES,
    parameter IST_STAGES  = `TNI_IST_STAGES(TRI_TEST),
    parameter L1T_SETS    = 64,   // node L1 per TRV: sets x ways x line
    parameter L1T_WAYS    = 4,
    parameter L1T_OOO     = 0,    // 1: the node L1s' hits pass their misses (tni_l1 OOO)
    parameter L1I_SETS    = 128,  // triangle L1 per IST
    parameter L1I_WAYS    = 4,
    parameter LINE_RECS   = 1,    // 64-byte records per cache line (power of two)
    parameter L1_PEND     = 128,  // requests in flight per L1 (power of two)
    parameter L1_MSHR     = 32,   // outstanding misses per L1 (power of two)
    parameter IST_JOBQ    = 32,   // jobs queued and in flight per IST lane (power of two)
    parameter IST_LANES   = 1,    // job lanes per IST (1, 2, 4), each with a triangle L1 of
                                  // L1I_SETS / IST_LANES sets: hit under miss across lanes
    parameter MEM_OUTST   = `TNI_MEM_OUTST,      // line requests in flight on the memory port (power of two)
    parameter MEM_IST_FIRST = `TNI_MEM_IST_FIRST, // 1: the triangle L1s' line requests go first to memory
                                  // (tni_mem_arb FIRST), once MEM_OUTST are in flight
    parameter RAY_BLOCK   = `TNI_RAY_BLOCK,      // rays dealt to a TRV in a row (0: to any TRV with room)
    parameter RAY_SPILL_DIV = `TNI_RAY_SPILL_DIV, // a TRV with SLOTS / RAY_SPILL_DIV free slots takes
                                             // a ray of a full TRV's block (0: none does)
    parameter PACKED      = 0,    // storage of nodes and triangles: 0 full, 1 packed
                                  // (fields at their format's width, model/layout.py)
    parameter QUANT       = 0,    // two-BVH nodes with child boxes quantized to k-bit
                                  // counts (k > 0; with PACKED = 1: storage quantized)
    parameter STALL_SEED  = 0     // verification: random stalls inside (0 = off)
) (
    input  wire                          clk,
    input  wire                          rst,
    /* verilator lint_off UNUSEDSIGNAL */   // ARCH uses one of the two BVHs
    input  wire [31:0]                   cfg_two_base,
    input  wire [31:0]                   cfg_classic_base,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [31:0]                   cfg_tri_base,
    input  wire [RAY_BITS-1:0]           s_ray,
    input  wire                          s_ray_valid,
    output wire                          s_ray_ready,
    output wire [HIT_BITS-1:0]           m_hit,
    output wire                          m_hit_valid,
    input  wire                          m_hit_ready,
    output wire [31:0]                   mem_req_addr,
    output wire                          mem_req_valid,
    input  wire                          mem_req_ready,
    input  wire [LINE_BITS-1:0]          mem_rsp_data,
    input  wire                          mem_rsp_valid,
    output wire                          mem_rsp_ready,
    output wire [2*N_TRV*TR_BITS-1:0]    tr_data,    // {ist, pass} per TRV
    output wire [2*N_TRV-1:0]            tr_valid,
    output wire [N_CNT*32-1:0]           counters
);

localparam W     = EXP_W + MAN_W + 1;
localparam BW    = BOX_EXP_W + BOX_MAN_W + 1;
localparam SW    = SLOTS > 1 ? $clog2(SLOTS) : 1;
localparam TI    = N_TRV > 1 ? $clog2(N_TRV) : 1;
localparam II    = N_IST > 1 ? $clog2(N_IST) : 1;
localparam TAG_W = TI + SW;
localparam LINE_BITS = 512 * LINE_RECS;
localparam NIL   = N_IST * IST_LANES;   // triangle L1s
localparam NP    = N_TRV + NIL;          // memory ports
localparam IL1_SETS = L1I_SETS / IST_LANES;
// a lane's primitives: blocks of one lane L1's lines (its sets), so that a lane's
// blocks fill every set of its L1
localparam LANE_SHIFT = $clog2(IL1_SETS) + $clog2(LINE_BITS / TRI_BITS);

`include "tni_layout.vh"
`include "tni_bus.vh"
`include "tni_bus_ray.vh"
localparam ST_W      = arch_st_w(ARCH);      // the TRV's token state
// (the widths spelled out, not BW and W: yosys 0.23 does not evaluate these calls with
// a localparam argument where a width depends on them)
localparam NODE_BITS = arch_node_bits(ARCH, PACKED, BOX_EXP_W + BOX_MAN_W + 1, QUANT);   // node record as stored
localparam TRI_BITS  = tni_triangle_bits(PACKED, EXP_W + MAN_W + 1);                     // triangle record as stored
`include "tni_bus_tok.vh"

generate
if (arch_ok(ARCH) == 0) begin : g_bad_arch
    tni_top_ARCH_is_not_an_architecture_of_tni_bus_vh u_error ();
end
if (N_TRV < 1) begin : g_bad_n_trv
    tni_top_N_TRV_must_be_at_least_1 u_error ();
end
if (N_IST < 1) begin : g_bad_n_ist
    tni_top_N_IST_must_be_at_least_1 u_error ();
end
if (EXP_W < 2 || MAN_W < 1 || EXP_W + MAN_W + 1 > 32) begin : g_bad_format
    tni_top_EXP_W_MAN_W_must_fit_a_32_bit_word u_error ();
end
if (BOX_EXP_W < 2 || BOX_MAN_W < 1 || BOX_EXP_W + BOX_MAN_W + 1 > 32) begin : g_bad_box_format
    tni_top_BOX_EXP_W_BOX_MAN_W_must_fit_a_32_bit_word u_error ();
end
if (PACKED < 0 || PACKED > 1) begin : g_bad_packed
    tni_top_PACKED_must_be_0_or_1 u_error ();
end
if (QUANT != 0 && (PACKED != 1 || ARCH != ARCH_TWO || QUANT < 2 || QUANT > BOX_MAN_W + 1
                   || BOX_EXP_W > 8)) begin : g_bad_quant
    tni_top_QUANT_needs_PACKED_ARCH_two_2_to_BOX_MAN_W_plus_1_and_BOX_EXP_W_at_most_8 u_error ();
end
if (LINE_RECS < 1 || (LINE_RECS & (LINE_RECS - 1)) != 0) begin : g_bad_line_recs
    tni_top_LINE_RECS_must_be_a_power_of_two u_error ();
end
if (L1T_SETS < 1 || (L1T_SETS & (L1T_SETS - 1)) != 0 || L1I_SETS < 1
    || (L1I_SETS & (L1I_SETS - 1)) != 0) begin : g_bad_sets
    tni_top_L1T_SETS_and_L1I_SETS_must_be_powers_of_two u_error ();
end
if (IST_LANES != 1 && IST_LANES != 2 && IST_LANES != 4 || L1I_SETS < IST_LANES) begin : g_bad_lanes
    tni_top_IST_LANES_must_be_1_2_or_4_and_at_most_L1I_SETS u_error ();
end
if (MEM_IST_FIRST != 0 && MEM_IST_FIRST != 1 || MEM_IST_FIRST != 0 && NP > 31) begin : g_bad_mem_first
    tni_top_MEM_IST_FIRST_must_be_0_or_1_and_1_takes_at_most_31_L1s u_error ();
end
if (RAY_BLOCK < 0 || RAY_BLOCK > 65536 || RAY_SPILL_DIV < 0 || RAY_SPILL_DIV > SLOTS) begin : g_bad_ray_block
    tni_top_RAY_BLOCK_must_be_0_to_65536_and_RAY_SPILL_DIV_0_to_SLOTS u_error ();
end
if (L1_PEND < 2 || (L1_PEND & (L1_PEND - 1)) != 0 || L1_MSHR < 1
    || (L1_MSHR & (L1_MSHR - 1)) != 0) begin : g_bad_l1
    tni_top_L1_PEND_and_L1_MSHR_must_be_powers_of_two u_error ();
end
endgenerate

// ------------------------------------------------------------------- reset
// rst is registered once at the unit's edge, in a copy per block (tni_preg KEEP:
// synthesis keeps the copies apart), so that no net reaches the whole unit and
// each copy drives one block's own reset tree.  The unit is therefore in reset
// from the cycle after rst rises to the cycle after it falls; s_ray_ready stays
// low until then, so that no ray is taken into a block that is being reset.
localparam NR = 2 * N_TRV + N_IST + NIL + 1;   // the TRVs, their L1s, the ISTs, theirs, the glue
localparam R_TRV = 0, R_TL1 = N_TRV, R_IST = 2 * N_TRV, R_IL1 = 2 * N_TRV + N_IST, R_GLUE = NR - 1;
wire [NR-1:0] rst_q;
genvar g;
generate
for (g = 0; g < NR; g = g + 1) begin : g_rst
    tni_preg #(.WIDTH(1), .KEEP(1)) u_rst (.clk(clk), .en(1'b1), .d(rst), .q(rst_q[g]));
end
endgenerate
wire rst_glue = rst_q[R_GLUE];

// ---------------------------------------------------------- ray distributor
// RAY_BLOCK = 0: a new ray goes to the first TRV that can take it, starting after
// the last one (the round-robin arbiter over the TRVs' readies).
// RAY_BLOCK > 0: the rays are dealt in blocks of RAY_BLOCK, the blocks to the TRVs
// in turn (ray k's home is TRV (k / RAY_BLOCK) mod N_TRV), so that neighbouring
// rays (a tile of the ray generator's walk) share one node L1 and a TRV meets
// every N_TRV-th block only: on a walk of several fronts (tb/tni/policy.py), a
// share of the fronts.  A ray whose home is full goes to a TRV with SLOTS /
// RAY_SPILL_DIV or more free slots (round robin among them; RAY_SPILL_DIV = 0: it
// waits for its home), so that a TRV that falls behind does not hold up the
// others, while a slot freed here and there does not scatter the blocks (a
// TRV's free slots: SLOTS less its slots_busy).
localparam OCC_W = SW + 1;          // a TRV's busy slots, 0..SLOTS
wire [N_TRV-1:0]       trv_ray_ready;
/* verilator lint_off UNUSEDSIGNAL */   // RAY_BLOCK = 0 deals without it
wire [N_TRV*OCC_W-1:0] trv_slots_busy;
/* verilator lint_on UNUSEDSIGNAL */
wire [TI-1:0]    rd_pick, rd_to;
wire             rd_found, rd_ok;
/* verilator lint_off UNUSEDSIGNAL */
wire [N_TRV-1:0] unused_rd_ready;
wire             unused_rd_data;
/* verilator lint_on UNUSEDSIGNAL */
generate
if (RAY_BLOCK == 0) begin : g_rd_any
    tni_arb #(.N(N_TRV), .WIDTH(1), .HOLD(0)) u_ray_dist (
        .clk(clk), .rst(rst_glue), .s_data({N_TRV{1'b0}}), .s_valid(trv_ray_ready), .s_ready(unused_rd_ready),
        .m_data(unused_rd_data), .m_index(rd_pick), .m_valid(rd_found), .m_ready(s_ray_valid));
    assign rd_to    = rd_pick;
    assign rd_ok    = rd_found;
end else begin : g_rd_block
    // the constants at the widths they are compared at
    localparam integer   LAST_TRV_I = N_TRV - 1, LAST_RAY_I = RAY_BLOCK - 1, SLOTS_I = SLOTS,
                         SPILL_I = RAY_SPILL_DIV == 0 ? 0 : SLOTS / RAY_SPILL_DIV;
    localparam [TI-1:0]  LAST_TRV = LAST_TRV_I[TI-1:0];
    localparam integer   BLK_W    = RAY_BLOCK > 1 ? $clog2(RAY_BLOCK) : 1;
    localparam [BLK_W-1:0] LAST_RAY = LAST_RAY_I[BLK_W-1:0];
    localparam [OCC_W:0] SPILL    = SPILL_I[OCC_W:0];
    localparam [OCC_W:0] ALL      = SLOTS_I[OCC_W:0];
    reg  [TI-1:0]    home;          // the TRV of this block
    reg  [BLK_W-1:0] taken;         // rays of the block dealt so far
    wire [N_TRV-1:0] rd_roomy;      // can take a ray of another's block
    wire             ray_fire = s_ray_valid && s_ray_ready;
    wire             home_ok  = trv_ray_ready[home];
    genvar gr;
    for (gr = 0; gr < N_TRV; gr = gr + 1) begin : g_room
        wire [OCC_W:0] room = ALL - {1'b0, trv_slots_busy[gr*OCC_W +: OCC_W]};
        assign rd_roomy[gr] = RAY_SPILL_DIV != 0 && trv_ray_ready[gr] && room >= SPILL;
    end
    tni_arb #(.N(N_TRV), .WIDTH(1), .HOLD(0)) u_ray_dist (
        .clk(clk), .rst(rst_glue), .s_data({N_TRV{1'b0}}), .s_valid(rd_roomy), .s_ready(unused_rd_ready),
        .m_data(unused_rd_data), .m_index(rd_pick), .m_valid(rd_found), .m_ready(s_ray_valid && !home_ok));
    assign rd_to = home_ok ? home : rd_pick;
    assign rd_ok = home_ok || rd_found;
    always @(posedge clk) begin
        if (ray_fire) begin
            taken <= taken + 1'b1;
            if (taken == LAST_RAY) begin
                taken <= {BLK_W{1'b0}};
                home  <= home == LAST_TRV ? {TI{1'b0}} : home + 1'b1;
            end
        end
        if (rst_glue) begin
            taken <= {BLK_W{1'b0}};
            home  <= {TI{1'b0}};
        end
    end
end
endgenerate
assign s_ray_ready = rd_ok && !rst_glue;

// ------------------------------------------------------------- TRV units
wire [N_TRV*(JOB_BITS+SW)-1:0] trv_job;
wire [N_TRV-1:0]               trv_job_valid, trv_job_ready;
wire [N_TRV*(RES_BITS+SW)-1:0] trv_res;
wire [N_TRV-1:0]               trv_res_valid, trv_res_ready;
wire [N_TRV*HIT_BITS-1:0]      trv_hit;
wire [N_TRV-1:0]               trv_hit_valid, trv_hit_ready;
wire [N_TRV*N_CNT*32-1:0]      trv_cnt;
wire [NP*32-1:0]               l1_req_addr;
wire [NP-1:0]                  l1_req_valid, l1_req_ready, l1_rsp_valid, l1_rsp_ready;
wire [LINE_BITS-1:0]           l1_rsp_data;
wire [NP*32-1:0]               l1_hits, l1_misses;

generate
for (g = 0; g < N_TRV; g = g + 1) begin : g_trv
    wire [31:0]      nreq_addr;
    wire [TOK_BITS-1:0] nreq_user, nrsp_user;
    wire             nreq_bypass, nreq_valid, nreq_ready, nrsp_valid, nrsp_ready;
    wire [NODE_BITS-1:0] nrsp_data;

    tni_trv #(.ARCH(ARCH), .EXP_W(EXP_W), .MAN_W(MAN_W), .BOX_EXP_W(BOX_EXP_W),
              .BOX_MAN_W(BOX_MAN_W), .STACK_DEPTH(STACK_DEPTH),
              .SLOTS(SLOTS), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS), .BOX_STAGES(BOX_STAGES),
              .PACKED(PACKED), .QUANT(QUANT), .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + 16 * g)) u_trv (
        .clk(clk), .rst(rst_q[R_TRV + g]),
        .cfg_node_base(ARCH == ARCH_TWO ? cfg_two_base : cfg_classic_base),
        .s_ray(s_ray), .s_ray_valid(s_ray_valid && rd_ok && rd_to == g),
        .s_ray_ready(trv_ray_ready[g]), .slots_busy(trv_slots_busy[g*OCC_W +: OCC_W]),
        .node_req_addr(nreq_addr), .node_req_user(nreq_user), .node_req_bypass(nreq_bypass),
        .node_req_valid(nreq_valid), .node_req_ready(nreq_ready),
        .node_rsp_data(nrsp_data), .node_rsp_user(nrsp_user), .node_rsp_valid(nrsp_valid),
        .node_rsp_ready(nrsp_ready),
        .m_job(trv_job[g*(JOB_BITS+SW) +: JOB_BITS+SW]), .m_job_valid(trv_job_valid[g]),
        .m_job_ready(trv_job_ready[g]),
        .s_res(trv_res[g*(RES_BITS+SW) +: RES_BITS+SW]), .s_res_valid(trv_res_valid[g]),
        .s_res_ready(trv_res_ready[g]),
        .m_hit(trv_hit[g*HIT_BITS +: HIT_BITS]), .m_hit_valid(trv_hit_valid[g]),
        .m_hit_ready(trv_hit_ready[g]),
        .tr_pass(tr_data[(2*g)*TR_BITS +: TR_BITS]), .tr_pass_valid(tr_valid[2*g]),
        .tr_ist(tr_data[(2*g+1)*TR_BITS +: TR_BITS]), .tr_ist_valid(tr_valid[2*g+1]),
        .counters(trv_cnt[g*N_CNT*32 +: N_CNT*32]));

    tni_l1 #(.REC_BITS(NODE_BITS), .LINE_RECS(LINE_BITS / NODE_BITS), .SETS(L1T_SETS),
             .WAYS(L1T_WAYS), .PEND(L1_PEND), .MSHR(L1_MSHR), .USER_W(TOK_BITS), .OOO(L1T_OOO),
             .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + 16 * g + 2)) u_l1 (
        .clk(clk), .rst(rst_q[R_TL1 + g]),
        .s_addr(nreq_addr), .s_user(nreq_user), .s_bypass(nreq_bypass), .s_valid(nreq_valid),
        .s_ready(nreq_ready),
        .m_data(nrsp_data), .m_user(nrsp_user), .m_valid(nrsp_valid), .m_ready(nrsp_ready),
        .mem_req_addr(l1_req_addr[g*32 +: 32]), .mem_req_valid(l1_req_valid[g]),
        .mem_req_ready(l1_req_ready[g]),
        .mem_rsp_data(l1_rsp_data), .mem_rsp_valid(l1_rsp_valid[g]), .mem_rsp_ready(l1_rsp_ready[g]),
        .cnt_hits(l1_hits[g*32 +: 32]), .cnt_misses(l1_misses[g*32 +: 32]));
end
endgenerate

// ------------------------------------------------- jobs: TRVs -> ISTs
wire [JOB_BITS+SW-1:0] job_d;
wire [TI-1:0]          job_trv;
wire                   job_valid, job_ready;
tni_arb #(.N(N_TRV), .WIDTH(JOB_BITS + SW)) u_job_arb (
    .clk(clk), .rst(rst_glue), .s_data(trv_job), .s_valid(trv_job_valid), .s_ready(trv_job_ready),
    .m_data(job_d), .m_index(job_trv), .m_valid(job_valid), .m_ready(job_ready));
// the job's tag is {TRV, slot}
wire [JOB_BITS+TAG_W-1:0] job_tagged = {job_trv, job_d};

wire [N_IST-1:0] ist_job_ready;
reg  [II-1:0]    ji_pick;
reg              ji_found;
integer          jk;
always @* begin
    ji_pick  = {II{1'b0}};
    ji_found = 1'b0;
    for (jk = 0; jk < N_IST; jk = jk + 1)
        if (!ji_found && ist_job_ready[jk]) begin
            ji_pick  = jk[II-1:0];
            ji_found = 1'b1;
        end
end
assign job_ready = ji_found;

// ------------------------------------------------------------- IST units
wire [N_IST*(RES_BITS+TAG_W)-1:0] ist_res;
wire [N_IST-1:0]                  ist_res_valid;
wire [N_IST*N_TRV-1:0]            ist_res_ready_to;   // [k*N_TRV + i]
wire [N_IST*32-1:0]               ist_tests, ist_jobs;

generate
for (g = 0; g < N_IST; g = g + 1) begin : g_ist
    localparam NL = IST_LANES;
    wire [NL*32-1:0]  treq_addr;
    wire [NL-1:0]     treq_user, treq_valid, treq_ready, trsp_user, trsp_valid, trsp_ready;
    wire [NL*512-1:0] trsp_data;   // full layout

    tni_ist #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TRI_TEST(TRI_TEST), .IST_STAGES(IST_STAGES),
              .TAG_W(TAG_W), .JOBQ(IST_JOBQ), .PACKED(PACKED), .LANES(NL),
              .LANE_SHIFT(LANE_SHIFT)) u_ist (
        .clk(clk), .rst(rst_q[R_IST + g]), .cfg_tri_base(cfg_tri_base),
        .s_job(job_tagged), .s_job_valid(job_valid && ji_found && ji_pick == g),
        .s_job_ready(ist_job_ready[g]),
        .tri_req_addr(treq_addr), .tri_req_user(treq_user), .tri_req_valid(treq_valid),
        .tri_req_ready(treq_ready),
        .tri_rsp_data(trsp_data), .tri_rsp_user(trsp_user), .tri_rsp_valid(trsp_valid),
        .tri_rsp_ready(trsp_ready),
        .m_res(ist_res[g*(RES_BITS+TAG_W) +: RES_BITS+TAG_W]), .m_res_valid(ist_res_valid[g]),
        .m_res_ready(|ist_res_ready_to[g*N_TRV +: N_TRV]),
        .cnt_tests(ist_tests[g*32 +: 32]), .cnt_jobs(ist_jobs[g*32 +: 32]));

    genvar l;
    for (l = 0; l < NL; l = l + 1) begin : g_lane
        localparam P = N_TRV + g * NL + l;    // memory port
        wire [TRI_BITS-1:0] trsp_rec;        // as stored
        tni_unpack #(.REC(1), .PACKED(PACKED), .EXP_W(EXP_W), .MAN_W(MAN_W), .BITS(TRI_BITS))
            u_unpack (.s_rec(trsp_rec), .m_rec(trsp_data[l*512 +: 512]));
        tni_l1 #(.REC_BITS(TRI_BITS), .LINE_RECS(LINE_BITS / TRI_BITS), .SETS(IL1_SETS), .WAYS(L1I_WAYS),
                 .PEND(L1_PEND), .MSHR(L1_MSHR), .USER_W(1),
                 .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + 16 * (N_TRV + g) + 5 + 7 * l)) u_l1 (
            .clk(clk), .rst(rst_q[R_IL1 + g * NL + l]),
            .s_addr(treq_addr[l*32 +: 32]), .s_user(treq_user[l]), .s_bypass(1'b0), .s_valid(treq_valid[l]),
            .s_ready(treq_ready[l]),
            .m_data(trsp_rec), .m_user(trsp_user[l]), .m_valid(trsp_valid[l]), .m_ready(trsp_ready[l]),
            .mem_req_addr(l1_req_addr[P*32 +: 32]), .mem_req_valid(l1_req_valid[P]),
            .mem_req_ready(l1_req_ready[P]),
            .mem_rsp_data(l1_rsp_data), .mem_rsp_valid(l1_rsp_valid[P]),
            .mem_rsp_ready(l1_rsp_ready[P]),
            .cnt_hits(l1_hits[P*32 +: 32]), .cnt_misses(l1_misses[P*32 +: 32]));
    end
end
endgenerate

// -------------------------------------------- results: ISTs -> their TRV
generate
for (g = 0; g < N_TRV; g = g + 1) begin : g_res
    wire [N_IST*(RES_BITS+SW)-1:0] in_d;
    wire [N_IST-1:0]               in_v, in_r;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [II-1:0]                  unused_idx;
    /* verilator lint_on UNUSEDSIGNAL */
    genvar k;
    for (k = 0; k < N_IST; k = k + 1) begin : g_in
        wire [RES_BITS+TAG_W-1:0] r = ist_res[k*(RES_BITS+TAG_W) +: RES_BITS+TAG_W];
        wire [TI-1:0] dest = r[RES_BITS + SW +: TI];
        assign in_d[k*(RES_BITS+SW) +: RES_BITS+SW] = r[RES_BITS+SW-1:0];
        assign in_v[k] = ist_res_valid[k] && (N_TRV == 1 || dest == g);
        assign ist_res_ready_to[k*N_TRV + g] = in_r[k];
    end
    tni_arb #(.N(N_IST), .WIDTH(RES_BITS + SW)) u_res_arb (
        .clk(clk), .rst(rst_glue), .s_data(in_d), .s_valid(in_v), .s_ready(in_r),
        .m_data(trv_res[g*(RES_BITS+SW) +: RES_BITS+SW]), .m_index(unused_idx),
        .m_valid(trv_res_valid[g]), .m_ready(trv_res_ready[g]));
end
endgenerate

// ---------------------------------------------------------------- hits
/* verilator lint_off UNUSEDSIGNAL */
wire [TI-1:0] unused_hit_idx;
/* verilator lint_on UNUSEDSIGNAL */
tni_arb #(.N(N_TRV), .WIDTH(HIT_BITS)) u_hit_arb (
    .clk(clk), .rst(rst_glue), .s_data(trv_hit), .s_valid(trv_hit_valid), .s_ready(trv_hit_ready),
    .m_data(m_hit), .m_index(unused_hit_idx), .m_valid(m_hit_valid), .m_ready(m_hit_ready));

// -------------------------------------------------------------- memory
tni_mem_arb #(.N(NP), .ADDR_W(32), .LINE_BITS(LINE_BITS), .OUTST(MEM_OUTST),
              .FIRST(MEM_IST_FIRST != 0 ? ((1 << NIL) - 1) << N_TRV : 0)) u_mem_arb (
    .clk(clk), .rst(rst_glue),
    .s_req_addr(l1_req_addr), .s_req_valid(l1_req_valid), .s_req_ready(l1_req_ready),
    .s_rsp_data(l1_rsp_data), .s_rsp_valid(l1_rsp_valid), .s_rsp_ready(l1_rsp_ready),
    .m_req_addr(mem_req_addr), .m_req_valid(mem_req_valid), .m_req_ready(mem_req_ready),
    .m_rsp_data(mem_rsp_data), .m_rsp_valid(mem_rsp_valid), .m_rsp_ready(mem_rsp_ready));

// ------------------------------------------------------------- counters
reg [32*N_CNT-1:0] sum;
integer ci, cu;
always @* begin
    sum = {32*N_CNT{1'b0}};
    for (cu = 0; cu < N_TRV; cu = cu + 1) begin
        for (ci = 0; ci < N_CNT; ci = ci + 1)
            sum[ci*32 +: 32] = sum[ci*32 +: 32] + trv_cnt[(cu*N_CNT + ci)*32 +: 32];
        sum[CT_NODE_L1_HITS*32 +: 32]   = sum[CT_NODE_L1_HITS*32 +: 32] + l1_hits[cu*32 +: 32];
        sum[CT_NODE_L1_MISSES*32 +: 32] = sum[CT_NODE_L1_MISSES*32 +: 32] + l1_misses[cu*32 +: 32];
    end
    for (cu = 0; cu < N_IST; cu = cu + 1) begin
        sum[CT_TRI_TESTS*32 +: 32]      = sum[CT_TRI_TESTS*32 +: 32] + ist_tests[cu*32 +: 32];
        sum[CT_IST_JOBS_TAKEN*32 +: 32] = sum[CT_IST_JOBS_TAKEN*32 +: 32] + ist_jobs[cu*32 +: 32];
    end
    for (cu = 0; cu < NIL; cu = cu + 1) begin
        sum[CT_TRI_L1_HITS*32 +: 32]    = sum[CT_TRI_L1_HITS*32 +: 32] + l1_hits[(N_TRV+cu)*32 +: 32];
        sum[CT_TRI_L1_MISSES*32 +: 32]  = sum[CT_TRI_L1_MISSES*32 +: 32] + l1_misses[(N_TRV+cu)*32 +: 32];
    end
end
assign counters = sum;

endmodule

`resetall
