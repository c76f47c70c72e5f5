// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Behavioural bench around tni_top (not synthesised): DRAM timing model, ray
// source and hit sink, and the step-trace writer.  Python (cocotb) only sets
// the run up, starts it and polls `done`; nothing here wakes Python per cycle.
//
// Plusargs: +mem=<file> (the model's memory image), +rays=<file> (layout RAY
// records), both big-endian 32-bit words read with $fread; +hits=<out file>,
// +trace=<out file or pipe> (optional): binary layout HIT and TRACE records,
// little-endian words, each run's stream opened by one record of TNI_MARK words.
// MEM_WORDS and MAX_RAYS are sized by the host from the scene and the batch
// (tb/tni/policy.py), up to the RTL's 32-bit byte addresses.
// Inputs set by cocotb before `start`: n_rays, cfg bases, DRAM latency,
// cycles per line, jitter, stall percentages, seed.
//
// DRAM: tb_dram.v, up to 512 requests in flight, responses in request order.
// The fixed model (the default): line k of a burst occupies the data bus for
// `dram_cpl` cycles (bandwidth) and arrives `dram_lat` cycles after its bus slot,
// plus a random jitter of up to `dram_jit` cycles.  Plusargs +dram_model=1 and
// the +dram_* timings (tb/tni/dram.py) select the LPDDR-class model instead.
module tb_tni #(
    parameter ARCH        = 0,        // 0 two-AABB, 1 single pipeline, 2 paper-style single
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
    parameter MEM_OUTST   = `TNI_MEM_OUTST,
    parameter MEM_IST_FIRST = `TNI_MEM_IST_FIRST,
    parameter RAY_BLOCK   = `TNI_RAY_BLOCK,
    parameter RAY_SPILL_DIV = `TNI_RAY_SPILL_DIV,
    parameter STALL_SEED  = 0,
    parameter PACKED      = 0,
    parameter QUANT       = 0,
    parameter MEM_WORDS   = 1 << 22,   // DRAM size in 32-bit words
    parameter MAX_RAYS    = 1 << 16,
    parameter N_CORE      = 0,         // 0: the T&I unit alone (tni_top); N: tni_sys, N cores and an L2
    parameter L2_BANKS    = 2,
    parameter L2_SETS     = 512,
    parameter L2_WAYS     = 8,
    parameter L2_PEND     = 256,
    parameter L2_MSHR     = 64
) (
    input  wire        clk,
    input  wire        rst_in,
    input  wire        start_in,
    input  wire [31:0] n_rays_in,
    input  wire [31:0] core_block_in,        // rays a ray source takes at a time (policy.CORE_BLOCK)
    input  wire [31:0] cfg_two_base_in,
    input  wire [31:0] cfg_classic_base_in,
    input  wire [31:0] cfg_tri_base_in,
    input  wire [31:0] dram_lat_in,
    input  wire [31:0] dram_cpl_in,
    input  wire [31:0] dram_jit_in,
    input  wire [31:0] src_stall_pct_in,
    input  wire [31:0] sink_stall_pct_in,
    input  wire [31:0] seed_in,
    output reg         done,
    output reg  [31:0] hits_done,
    output reg  [63:0] cycle,
    output reg  [63:0] first_cycle,
    output reg  [63:0] last_cycle,
    output wire [63:0] dram_lines,
    output wire [63:0] dram_row_hits,
    output wire [63:0] dram_row_misses,
    output wire [63:0] dram_row_empties,
    output wire [63:0] dram_bus_ps,
    output wire [63:0] dram_refresh_waits,
    output wire [N_CNT*32-1:0] counters,
    output wire [31:0] l2_hits,
    output wire [31:0] l2_misses,
    output wire [NC*32-1:0] core_rays,  // rays each ray source sent (source 0 lowest)
    output wire [NC*N_TRV*32-1:0] trv_rays,   // rays each TRV took (core c's TRV t: c * N_TRV + t)
    output wire [31:0] rule_errors     // valid/ready rule breaks on tni_top's streams
);

localparam W  = EXP_W + MAN_W + 1;
localparam BW = BOX_EXP_W + BOX_MAN_W + 1;
localparam LINE_BITS  = 512 * LINE_RECS;
localparam LINE_WORDS = LINE_BITS / 32;
localparam NC = N_CORE > 0 ? N_CORE : 1;      // ray sources: one per core

`include "tni_layout.vh"
`include "tni_bus.vh"
`include "tni_bus_ray.vh"


// Every input is registered once: Verilator then evaluates no logic of the unit
// when cocotb touches an input (clk excepted), which doubles the simulation speed.
reg        rst, start;
reg [31:0] n_rays, cfg_two_base, cfg_classic_base, cfg_tri_base, dram_lat, dram_cpl, dram_jit;
reg [31:0] core_block;
reg [31:0] src_stall_pct, sink_stall_pct, seed;
always @(posedge clk) begin
    rst            <= rst_in;
    start          <= start_in;
    n_rays         <= n_rays_in;
    core_block     <= core_block_in;
    cfg_two_base   <= cfg_two_base_in;
    cfg_classic_base <= cfg_classic_base_in;
    cfg_tri_base   <= cfg_tri_base_in;
    dram_lat       <= dram_lat_in;
    dram_cpl       <= dram_cpl_in;
    dram_jit       <= dram_jit_in;
    src_stall_pct  <= src_stall_pct_in;
    sink_stall_pct <= sink_stall_pct_in;
    seed           <= seed_in;
end

// ------------------------------------------------------------ memories
reg [31:0] mem  [0:MEM_WORDS-1];
reg [31:0] rays [0:MAX_RAYS*TNI_RAY_WORDS-1];
integer fd_hits, fd_trace, fd_rate;
reg [31:0] rate_every;
reg [8*512-1:0] path;

integer fd_in, n_read;
initial begin
    if ($value$plusargs("mem=%s", path)) begin
        fd_in = $fopen(path, "rb");
        n_read = $fread(mem, fd_in);
        $fclose(fd_in);
    end
    if ($value$plusargs("rays=%s", path)) begin
        fd_in = $fopen(path, "rb");
        n_read = $fread(rays, fd_in);
        $fclose(fd_in);
    end
    fd_hits = 0;
    fd_trace = 0;
    fd_rate = 0;
    if ($value$plusargs("hits=%s", path)) fd_hits = $fopen(path, "wb");
    if ($value$plusargs("trace=%s", path)) fd_trace = $fopen(path, "wb");
    if ($value$plusargs("rate=%s", path)) fd_rate = $fopen(path, "w");
    if (!$value$plusargs("rate_every=%d", rate_every)) rate_every = 65536;
end

// output records (layout HIT and TRACE): one $fwrite each; %u writes a wide value
// as little-endian 32-bit words, word 0 first, in both simulators
reg [32*TNI_HIT_WORDS-1:0]   hit_rec;
reg [32*TNI_TRACE_WORDS-1:0] tr_rec;
function [31:0] zx;          // a float field in the low bits of its word
    input [W-1:0] f;
    begin
        zx = 32'd0;
        zx[W-1:0] = f;
    end
endfunction

// ------------------------------------------------------------- the unit
wire [NC*RAY_BITS-1:0] s_ray;
wire [NC-1:0]        s_ray_valid;
reg                  running;
wire [NC-1:0]        s_ray_ready;
wire [HIT_BITS-1:0]  m_hit;
wire                 m_hit_valid;
reg                  m_hit_ready;
wire [31:0]          mem_req_addr;
wire                 mem_req_valid, mem_req_ready;
wire [LINE_BITS-1:0] mem_rsp_data;
wire                 mem_rsp_valid, mem_rsp_ready;
wire [NC*2*N_TRV*TR_BITS-1:0] tr_data;
wire [NC*2*N_TRV-1:0] tr_valid;

generate
if (N_CORE == 0) begin : g_unit
tni_top #(.ARCH(ARCH), .EXP_W(EXP_W), .MAN_W(MAN_W), .BOX_EXP_W(BOX_EXP_W), .BOX_MAN_W(BOX_MAN_W), .N_TRV(N_TRV), .N_IST(N_IST), .STACK_DEPTH(STACK_DEPTH),
          .SLOTS(SLOTS), .TRI_TEST(TRI_TEST), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS),
          .BOX_STAGES(BOX_STAGES), .IST_STAGES(IST_STAGES), .L1T_SETS(L1T_SETS), .L1T_WAYS(L1T_WAYS), .L1T_OOO(L1T_OOO), .L1I_SETS(L1I_SETS), .L1I_WAYS(L1I_WAYS),
          .LINE_RECS(LINE_RECS), .L1_PEND(L1_PEND), .L1_MSHR(L1_MSHR), .IST_JOBQ(IST_JOBQ), .IST_LANES(IST_LANES), .STALL_SEED(STALL_SEED), .PACKED(PACKED), .QUANT(QUANT),
          .MEM_OUTST(MEM_OUTST), .MEM_IST_FIRST(MEM_IST_FIRST), .RAY_BLOCK(RAY_BLOCK), .RAY_SPILL_DIV(RAY_SPILL_DIV)) dut (
    .clk(clk), .rst(rst), .cfg_two_base(cfg_two_base), .cfg_classic_base(cfg_classic_base),
    .cfg_tri_base(cfg_tri_base),
    .s_ray(s_ray), .s_ray_valid(s_ray_valid), .s_ray_ready(s_ray_ready),
    .m_hit(m_hit), .m_hit_valid(m_hit_valid), .m_hit_ready(m_hit_ready),
    .mem_req_addr(mem_req_addr), .mem_req_valid(mem_req_valid), .mem_req_ready(mem_req_ready),
    .mem_rsp_data(mem_rsp_data), .mem_rsp_valid(mem_rsp_valid), .mem_rsp_ready(mem_rsp_ready),
    .tr_data(tr_data), .tr_valid(tr_valid), .counters(counters));
assign l2_hits   = 32'd0;
assign l2_misses = 32'd0;
end else begin : g_sys
tni_sys #(.N_CORE(N_CORE), .ARCH(ARCH), .EXP_W(EXP_W), .MAN_W(MAN_W), .BOX_EXP_W(BOX_EXP_W), .BOX_MAN_W(BOX_MAN_W),
          .N_TRV(N_TRV), .N_IST(N_IST), .STACK_DEPTH(STACK_DEPTH), .SLOTS(SLOTS), .TRI_TEST(TRI_TEST),
          .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS), .BOX_STAGES(BOX_STAGES), .IST_STAGES(IST_STAGES),
          .L1T_SETS(L1T_SETS), .L1T_WAYS(L1T_WAYS), .L1T_OOO(L1T_OOO), .L1I_SETS(L1I_SETS), .L1I_WAYS(L1I_WAYS),
          .LINE_RECS(LINE_RECS), .L1_PEND(L1_PEND), .L1_MSHR(L1_MSHR), .IST_JOBQ(IST_JOBQ), .IST_LANES(IST_LANES), .PACKED(PACKED), .QUANT(QUANT),
          .MEM_IST_FIRST(MEM_IST_FIRST), .RAY_BLOCK(RAY_BLOCK), .RAY_SPILL_DIV(RAY_SPILL_DIV),
          .L2_BANKS(L2_BANKS), .L2_SETS(L2_SETS), .L2_WAYS(L2_WAYS), .L2_PEND(L2_PEND), .L2_MSHR(L2_MSHR),
          .STALL_SEED(STALL_SEED)) dut (
    .clk(clk), .rst(rst), .cfg_two_base(cfg_two_base), .cfg_classic_base(cfg_classic_base),
    .cfg_tri_base(cfg_tri_base),
    .s_ray(s_ray), .s_ray_valid(s_ray_valid), .s_ray_ready(s_ray_ready),
    .m_hit(m_hit), .m_hit_valid(m_hit_valid), .m_hit_ready(m_hit_ready),
    .mem_req_addr(mem_req_addr), .mem_req_valid(mem_req_valid), .mem_req_ready(mem_req_ready),
    .mem_rsp_data(mem_rsp_data), .mem_rsp_valid(mem_rsp_valid), .mem_rsp_ready(mem_rsp_ready),
    .tr_data(tr_data), .tr_valid(tr_valid), .counters(counters), .l2_hits(l2_hits), .l2_misses(l2_misses));
end
endgenerate

// xorshift32 generators, one per random decision, stepped every cycle
function [31:0] xs32;
    input [31:0] x;
    reg   [31:0] y;
    begin
        y = x ^ (x << 13);
        y = y ^ (y >> 17);
        xs32 = y ^ (y << 5);
    end
endfunction
reg [31:0] rng_src, rng_sink, rng_dram;
always @(posedge clk) begin
    rng_src  <= xs32(rng_src);
    rng_sink <= xs32(rng_sink);
    rng_dram <= xs32(rng_dram);
    if (rst) begin
        rng_src  <= seed ^ 32'h1234_5679;
        rng_sink <= seed ^ 32'h9E37_79B9;
        rng_dram <= seed ^ 32'h7F4A_7C15;
    end
end
wire src_stall  = (rng_src % 100) < src_stall_pct;
wire sink_stall = (rng_sink % 100) < sink_stall_pct;

// ----------------------------------------------------------- ray sources
// one per core.  The rays sit in send order; a core's source takes the next
// core_block of them when it has sent its last (every source at the start), so
// the cores are dealt blocks as they take rays: one that runs ahead takes more,
// and none waits at the end of a frame on another's fixed share.  Claims of one
// cycle go in core order.  The unit alone (one source) sends 0 .. n_rays - 1.
reg  [31:0]     next_base;    // the first ray no source has claimed
wire [NC-1:0]   claim;        // sources that take a block this cycle
reg  [NC*32-1:0] claim_base;  // the block each claiming source takes
reg  [31:0]     next_base_d;
integer cc;
always @* begin
    next_base_d = next_base;
    for (cc = 0; cc < NC; cc = cc + 1) begin
        claim_base[cc*32 +: 32] = next_base_d;
        if (claim[cc])
            next_base_d = next_base_d + core_block;
    end
end
always @(posedge clk) begin
    if (running)
        next_base <= next_base_d;
    if (rst || (start && !running && !done))
        next_base <= 0;
end
function [W-1:0] rf;          // a triangle-format field
    input [31:0] word;
    rf = word[W-1:0];
endfunction
function [BW-1:0] rbf;        // a box-format field
    input [31:0] word;
    rbf = word[BW-1:0];
endfunction
genvar gc;
generate
for (gc = 0; gc < NC; gc = gc + 1) begin : g_src
reg  [31:0] pos;                // the ray offered next
reg  [31:0] lim;                // the end of this source's block
reg         need;               // no block yet: claim one
reg  [31:0] n_sent;             // rays sent since the start
reg         valid;
wire [31:0] rw = pos * TNI_RAY_WORDS;
wire [RAY_BITS-1:0] r;
assign r[RB_ID +: 32]    = rays[rw + TNI_RAY_ID_W];
assign r[RB_ANY]         = rays[rw + TNI_RAY_KIND_W][TNI_RAY_KIND_LSB];
assign r[RB_K +: 6]      = {rays[rw + TNI_RAY_KZ_W][TNI_RAY_KZ_LSB +: 2],
                            rays[rw + TNI_RAY_KY_W][TNI_RAY_KY_LSB +: 2],
                            rays[rw + TNI_RAY_KX_W][TNI_RAY_KX_LSB +: 2]};
assign r[RB_ORG +: 3*W]  = {rf(rays[rw + TNI_RAY_ORG_Z_W]), rf(rays[rw + TNI_RAY_ORG_Y_W]), rf(rays[rw + TNI_RAY_ORG_X_W])};
assign r[RB_DIR +: 3*W]  = {rf(rays[rw + TNI_RAY_DIR_Z_W]), rf(rays[rw + TNI_RAY_DIR_Y_W]), rf(rays[rw + TNI_RAY_DIR_X_W])};
assign r[RB_INV +: 3*BW] = {rbf(rays[rw + TNI_RAY_INV_Z_W]), rbf(rays[rw + TNI_RAY_INV_Y_W]), rbf(rays[rw + TNI_RAY_INV_X_W])};
assign r[RB_BORG_MIN +: 3*BW] = {rbf(rays[rw + TNI_RAY_BORG_MIN_Z_W]), rbf(rays[rw + TNI_RAY_BORG_MIN_Y_W]), rbf(rays[rw + TNI_RAY_BORG_MIN_X_W])};
assign r[RB_BORG_MAX +: 3*BW] = {rbf(rays[rw + TNI_RAY_BORG_MAX_Z_W]), rbf(rays[rw + TNI_RAY_BORG_MAX_Y_W]), rbf(rays[rw + TNI_RAY_BORG_MAX_X_W])};
assign r[RB_BTMIN +: BW] = rbf(rays[rw + TNI_RAY_BTMIN_W]);
assign r[RB_BTMAX +: BW] = rbf(rays[rw + TNI_RAY_BTMAX_W]);
assign r[RB_TMIN +: W]   = rf(rays[rw + TNI_RAY_TMIN_W]);
assign r[RB_TMAX +: W]   = rf(rays[rw + TNI_RAY_TMAX_W]);
assign r[RB_SHEAR +: 3*W] = {rf(rays[rw + TNI_RAY_SHEAR_Z_W]), rf(rays[rw + TNI_RAY_SHEAR_Y_W]), rf(rays[rw + TNI_RAY_SHEAR_X_W])};
assign s_ray[gc*RAY_BITS +: RAY_BITS] = r;
assign s_ray_valid[gc] = valid;

// a ray once offered stays offered until taken
wire        sent = valid && s_ray_ready[gc];
wire [31:0] base = claim_base[gc*32 +: 32];
assign claim[gc] = running && (need || (sent && pos + 1 >= lim));
assign core_rays[gc*32 +: 32] = n_sent;
always @(posedge clk) begin
    if (start && !running && !done) begin
        need   <= 1'b1;
        valid  <= 1'b0;
        n_sent <= 0;
    end
    if (sent)
        n_sent <= n_sent + 1;
    if (claim[gc]) begin
        need  <= 1'b0;
        pos   <= base;
        lim   <= (base < n_rays && n_rays - base > core_block) ? base + core_block : n_rays;
        valid <= base < n_rays && !src_stall;
    end else if (running) begin
        if (sent) begin
            pos   <= pos + 1;
            valid <= (pos + 1 < lim) && !src_stall;
        end else if (!valid) begin
            valid <= (pos < lim) && !src_stall;
        end
    end
    if (rst) begin
        valid  <= 1'b0;
        need   <= 1'b1;
        pos    <= 0;
        lim    <= 0;
        n_sent <= 0;
    end
end
end
endgenerate


always @(posedge clk) begin
    cycle <= cycle + 1;
    if (start && !running && !done) begin
        running     <= 1'b1;
        if (fd_hits != 0) $fwrite(fd_hits, "%u", {TNI_HIT_WORDS{TNI_MARK}});
        if (fd_trace != 0) $fwrite(fd_trace, "%u", {TNI_TRACE_WORDS{TNI_MARK}});
    end
    if (running && |(s_ray_valid & s_ray_ready) && first_cycle == 64'hFFFF_FFFF_FFFF_FFFF)
        first_cycle <= cycle;
    // hit sink
    m_hit_ready <= !sink_stall;
    if (m_hit_valid && m_hit_ready) begin
        if (fd_hits != 0) begin
            hit_rec = 0;
            hit_rec[32*TNI_HIT_RAY_ID_W +: 32] = m_hit[HB_ID +: 32];
            hit_rec[32*TNI_HIT_HIT_W + TNI_HIT_HIT_LSB +: TNI_HIT_HIT_BITS] = m_hit[HB_HIT];
            hit_rec[32*TNI_HIT_PRIM_ID_W +: 32] = m_hit[HB_PRIM +: 32];
            hit_rec[32*TNI_HIT_T_W +: 32] = zx(m_hit[HB_T +: W]);
            hit_rec[32*TNI_HIT_U_W +: 32] = zx(m_hit[HB_U +: W]);
            hit_rec[32*TNI_HIT_V_W +: 32] = zx(m_hit[HB_V +: W]);
            $fwrite(fd_hits, "%u", hit_rec);
        end
        hits_done  <= hits_done + 1;
        last_cycle <= cycle;
        if (hits_done + 1 == n_rays) begin
            done <= 1'b1;
            running <= 1'b0;
            if (fd_hits != 0) $fflush(fd_hits);
            if (fd_trace != 0) $fflush(fd_trace);
        end
    end
    if (rst) begin
        running     <= 1'b0;
        done        <= 1'b0;
        m_hit_ready <= 1'b0;
        hits_done   <= 0;
        cycle       <= 0;
        first_cycle <= 64'hFFFF_FFFF_FFFF_FFFF;
        last_cycle  <= 0;
    end
end

// +rate=<file> (TNI_RATE=N): every N cycles of the run (+rate_every=N) and at its
// last hit a line "cycle hits_done dram_lines" and each ray source's rays sent: throughput
// and memory traffic over time
integer rc;
wire rate_last = m_hit_valid && m_hit_ready && hits_done + 1 == n_rays;
always @(posedge clk)
    if (fd_rate != 0 && !rst && running && (cycle % rate_every == 0 || rate_last)) begin
        $fwrite(fd_rate, "%0d %0d %0d", cycle, hits_done + {31'd0, m_hit_valid && m_hit_ready}, dram_lines);
        for (rc = 0; rc < NC; rc = rc + 1) $fwrite(fd_rate, " %0d", core_rays[rc*32 +: 32]);
        $fwrite(fd_rate, "\n");
        if (rate_last) $fflush(fd_rate);
    end

// ------------------------------- the valid/ready rule on every stream of tni_top
// its outputs (m_hit, mem_req) and, to keep the bench honest, its inputs
wire [31:0] re_hit, re_req, re_rsp;
wire [NC*32-1:0] re_rays;
generate
for (gc = 0; gc < NC; gc = gc + 1) begin : g_rule_ray
    tni_rule_check #(.WIDTH(RAY_BITS), .NAME("s_ray")) u_rule_ray (
        .clk(clk), .rst(rst), .data(s_ray[gc*RAY_BITS +: RAY_BITS]), .valid(s_ray_valid[gc]),
        .ready(s_ray_ready[gc]), .errors(re_rays[gc*32 +: 32]));
end
endgenerate
reg [31:0] re_ray;
integer ri;
always @* begin
    re_ray = 32'd0;
    for (ri = 0; ri < NC; ri = ri + 1) re_ray = re_ray + re_rays[ri*32 +: 32];
end
tni_rule_check #(.WIDTH(HIT_BITS), .NAME("m_hit")) u_rule_hit (
    .clk(clk), .rst(rst), .data(m_hit), .valid(m_hit_valid), .ready(m_hit_ready), .errors(re_hit));
tni_rule_check #(.WIDTH(32), .NAME("mem_req")) u_rule_req (
    .clk(clk), .rst(rst), .data(mem_req_addr), .valid(mem_req_valid), .ready(mem_req_ready),
    .errors(re_req));
tni_rule_check #(.WIDTH(LINE_BITS), .NAME("mem_rsp")) u_rule_rsp (
    .clk(clk), .rst(rst), .data(mem_rsp_data), .valid(mem_rsp_valid), .ready(mem_rsp_ready),
    .errors(re_rsp));
assign rule_errors = re_ray + re_hit + re_req + re_rsp;

// ------------------------------------------ +debug: profile; +debug_events: every event
reg debug, debug_events;
integer di;
initial begin
    debug        = $test$plusargs("debug");
    debug_events = $test$plusargs("debug_events");
end
always @(posedge clk)
    if (debug_events && !rst) begin
        for (di = 0; di < NC; di = di + 1)
            if (s_ray_valid[di] && s_ray_ready[di]) $display("%0d: ray %0d in", cycle, s_ray[di*RAY_BITS + RB_ID +: 32]);
        if (mem_req_valid && mem_req_ready) $display("%0d: mem req %h", cycle, mem_req_addr);
        if (mem_rsp_valid && mem_rsp_ready) $display("%0d: mem rsp", cycle);
        if (m_hit_valid && m_hit_ready) $display("%0d: hit ray %0d", cycle, m_hit[HB_ID +: 32]);
    end

// the rays each TRV took: how the unit's ray distributor dealt them
genvar gt;
generate
for (gc = 0; gc < NC; gc = gc + 1) begin : g_trv_rays
    for (gt = 0; gt < N_TRV; gt = gt + 1) begin : g_t
        wire take;
        reg [31:0] n;
        if (N_CORE == 0) begin : g_unit_take
            assign take = g_unit.dut.g_trv[gt].u_trv.s_ray_valid && g_unit.dut.g_trv[gt].u_trv.s_ray_ready;
        end else begin : g_sys_take
            assign take = g_sys.dut.g_core[gc].u_core.g_trv[gt].u_trv.s_ray_valid
                          && g_sys.dut.g_core[gc].u_core.g_trv[gt].u_trv.s_ray_ready;
        end
        always @(posedge clk) begin
            if (take) n <= n + 32'd1;
            if (rst) n <= 32'd0;
        end
        assign trv_rays[(gc * N_TRV + gt)*32 +: 32] = n;
    end
end
endgenerate

// +debug: where TRV 0 and IST 0 spend their cycles (printed when done; of core 0
// in a system).  The IST waits on data when it has a job's ray and no triangle.
wire dq_a_valid, dq_a_ready, dq_d_valid, dq_d_ready, dq_l1_out, dq_dp, dq_dp_in_valid, dq_dp_in_ready;
wire [IST_LANES-1:0] dq_seq_valid, dq_seq_ready, dq_jq_valid, dq_jd_valid;
wire [SLOTS-1:0] dq_busy;
wire [$clog2(L1_PEND):0] dq_l1_pend;
// the probes of the core at hierarchy C (the unit itself, or core 0 of a system)
`define TNI_PROBE(C) \
    assign dq_a_valid   = C.g_trv[0].u_trv.node_req_valid; \
    assign dq_a_ready   = C.g_trv[0].u_trv.node_req_ready; \
    assign dq_d_valid   = C.g_trv[0].u_trv.d_valid; \
    assign dq_d_ready   = C.g_trv[0].u_trv.d_ready; \
    assign dq_busy      = C.g_trv[0].u_trv.busy; \
    assign dq_l1_out    = C.g_trv[0].u_trv.node_rsp_valid; \
    assign dq_l1_pend   = C.g_trv[0].u_l1.q_count; \
    assign dq_dp        = C.g_ist[0].u_ist.dp_fire; \
    assign dq_seq_valid = C.g_ist[0].u_ist.tri_req_valid; \
    assign dq_seq_ready = C.g_ist[0].u_ist.tri_req_ready; \
    assign dq_jq_valid  = C.g_ist[0].u_ist.jq_valid; \
    assign dq_jd_valid  = C.g_ist[0].u_ist.jd_valid; \
    assign dq_dp_in_valid = C.g_ist[0].u_ist.dp_in_valid; \
    assign dq_dp_in_ready = C.g_ist[0].u_ist.dp_in_ready;
generate
if (N_CORE == 0) begin : g_probe
    `TNI_PROBE(g_unit.dut)
end else begin : g_probe
    `TNI_PROBE(g_sys.dut.g_core[0].u_core)
end
endgenerate
`undef TNI_PROBE
reg [63:0] p_a_idle, p_a_block, p_d_valid, p_d_stall, p_busy_slots, p_l1_out, p_ist_dp, p_ist_seq_block,
           p_ist_jq_empty, p_l1_pend, p_ist_wait, p_ist_held;
always @(posedge clk) begin
    if (running && debug) begin
        p_a_idle  <= p_a_idle  + {63'd0, !dq_a_valid};
        p_a_block <= p_a_block + {63'd0, dq_a_valid && !dq_a_ready};
        p_d_valid <= p_d_valid + {63'd0, dq_d_valid};
        p_d_stall <= p_d_stall + {63'd0, dq_d_valid && !dq_d_ready};
        p_busy_slots <= p_busy_slots + $countones(dq_busy);
        p_l1_out  <= p_l1_out + {63'd0, dq_l1_out};
        p_l1_pend <= p_l1_pend + {{(63 - $clog2(L1_PEND)){1'b0}}, dq_l1_pend};
        p_ist_dp  <= p_ist_dp + {63'd0, dq_dp};
        p_ist_seq_block <= p_ist_seq_block + {63'd0, |(dq_seq_valid & ~dq_seq_ready)};
        p_ist_jq_empty  <= p_ist_jq_empty + {63'd0, !(|dq_jq_valid)};
        p_ist_wait <= p_ist_wait + {63'd0, (|dq_jd_valid) && !dq_dp_in_valid};
        p_ist_held <= p_ist_held + {63'd0, dq_dp_in_valid && !dq_dp_in_ready};
    end
    if (rst) begin
        p_a_idle <= 0; p_a_block <= 0; p_d_valid <= 0; p_d_stall <= 0; p_busy_slots <= 0;
        p_l1_out <= 0; p_ist_dp <= 0; p_ist_seq_block <= 0; p_ist_jq_empty <= 0; p_l1_pend <= 0;
        p_ist_wait <= 0; p_ist_held <= 0;
    end
    if (debug && m_hit_valid && m_hit_ready && hits_done + 1 == n_rays)
        $display("profile over %0d cycles: TRV0 A idle %0d blocked %0d; D valid %0d stalled %0d; busy slots avg %0d; L1 out valid %0d, pend avg %0d; IST tests %0d, seq blocked %0d, no job %0d, waiting on data %0d, held by the datapath %0d",
                 cycle - first_cycle, p_a_idle, p_a_block, p_d_valid, p_d_stall, p_busy_slots / (cycle - first_cycle),
                 p_l1_out, p_l1_pend / (cycle - first_cycle), p_ist_dp, p_ist_seq_block, p_ist_jq_empty,
                 p_ist_wait, p_ist_held);
end

// ---------------------------------------------------------- step traces
integer ti;
always @(posedge clk)
    if (fd_trace != 0 && !rst)
        for (ti = 0; ti < 2 * N_TRV * NC; ti = ti + 1)
            if (tr_valid[ti]) begin
                tr_rec = 0;
                tr_rec[32*TNI_TRACE_RAY_W +: 32]  = tr_data[ti*TR_BITS + TB_RAY +: 32];
                tr_rec[32*TNI_TRACE_NODE_W +: 32] = tr_data[ti*TR_BITS + TB_NODE +: 32];
                tr_rec[32*TNI_TRACE_NEXT_W +: 32] = tr_data[ti*TR_BITS + TB_NEXT +: 32];
                tr_rec[32*TNI_TRACE_KIND_W + TNI_TRACE_KIND_LSB +: TNI_TRACE_KIND_BITS] =
                    tr_data[ti*TR_BITS + TB_KIND +: 3];
                tr_rec[32*TNI_TRACE_HITS_W + TNI_TRACE_HITS_LSB +: TNI_TRACE_HITS_BITS] =
                    tr_data[ti*TR_BITS + TB_HITS +: 8];
                tr_rec[32*TNI_TRACE_ACTION_W + TNI_TRACE_ACTION_LSB +: TNI_TRACE_ACTION_BITS] =
                    tr_data[ti*TR_BITS + TB_ACT +: 8];
                tr_rec[32*TNI_TRACE_NPOP_W + TNI_TRACE_NPOP_LSB +: TNI_TRACE_NPOP_BITS] =
                    tr_data[ti*TR_BITS + TB_NPOP +: 8];
                tr_rec[32*TNI_TRACE_CYCLE_W +: 32] = cycle[31:0];
                $fwrite(fd_trace, "%u", tr_rec);
            end

// ---------------------------------------------------------------- DRAM
// its timing is tb_dram's; the line is read when the request is queued (the
// memory does not change during a run).  Reading `mem` in an `always @*` instead
// makes Icarus build an event on every one of its words: the 1,136-cycle
// `make sim SIM=icarus RES=4x2 N_TRV=1` took 506 s that way and takes 8 s this way.
wire       dram_full, dram_head;
wire [8:0] dram_wr, dram_rd;
tb_dram #(.LINE_BYTES(LINE_BITS / 8)) u_dram (
    .clk(clk), .rst(rst), .cycle(cycle),
    .req_fire(mem_req_valid && mem_req_ready), .req_addr(mem_req_addr),
    .rsp_fire(mem_rsp_valid && mem_rsp_ready),
    .lat(dram_lat), .lat_cpl(dram_cpl), .jit(dram_jit), .rnd(rng_dram),
    .full(dram_full), .head_ready(dram_head), .wr_idx(dram_wr), .rd_idx(dram_rd),
    .lines(dram_lines), .row_hits(dram_row_hits), .row_misses(dram_row_misses),
    .row_empties(dram_row_empties), .bus_ps(dram_bus_ps), .refresh_waits(dram_refresh_waits));
assign mem_req_ready = !dram_full;
assign mem_rsp_valid = dram_head;

reg [LINE_BITS-1:0] q_data [0:511];
reg [LINE_BITS-1:0] req_line;
assign mem_rsp_data = q_data[dram_rd];
integer mw;

always @(posedge clk)
    if (mem_req_valid && mem_req_ready) begin
        for (mw = 0; mw < LINE_WORDS; mw = mw + 1)
            req_line[mw*32 +: 32] = mem[(mem_req_addr >> 2) + mw];
        q_data[dram_wr] <= req_line;
    end

endmodule

`resetall
