// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Traversal unit (TRV): the machine every architecture shares, around the step
// module of one architecture (ARCH: tni_step_two, the paper's two-AABB TRV;
// tni_step_single, its single-pipeline baseline, lean; tni_step_paper, the
// baseline as the paper draws it).  docs/rtl.md draws the split.
//
//   FIFO#2 (s_ray) ────────┐                              ┌──────── step module ────────┐
//   FIFO#1 (s_res) ─► r1 ──┼─► A: arbiter ─► a0 ─► L1 ─►  │ C: node decode, ray-AABB(s) │ ─► D ─► E ─┬─► FIFO#0 ─► r0
//   r0 ────────────────────┘   (ray buffer)               │ D: next-state decision      │            ├─► job FIFO ─► m_job (IST)
//                                                         └─────────────────────────────┘            └─► hit queues ─► m_hit
//
// Register slices (tni_skid) sit between A and the node L1 and between the L1
// and C, so that neither the L1's lookup nor C's ray-buffer read shares a cycle
// with the logic before it.  Register stages (tni_stage) hold FIFO#0's and
// FIFO#1's heads (r0, r1), so that A decides from registers; A's token (a0), so
// that the fetch address has a cycle of its own; and D's decision with what a
// pop would find for E, which completes the pass.
//
// The core holds what does not depend on the architecture: the ray buffer (one
// slot per ray in flight: the ray, its hit record, short stack, continuation
// after an IST job), slot allocation, FIFO#0 and FIFO#1 and the arbiter over
// them (stage A), the short stack's pop (tni_stack_pop, at D) and next state
// (tni_stack_next, at E), the job FIFO and the hit queues, the update from IST
// results, counters and the step trace.  The step module decodes the node
// record, tests the boxes and decides the ray's next state at stage D; the core
// turns its decision into a token for FIFO#0, a job or a finished ray at E.
//
// Every ray in flight owns one slot and exactly one token (tni_bus_tok.vh) that
// circulates: A, the node L1, the step pipeline, D, E, and FIFO#0, or the IST
// and FIFO#1.  FIFO#0 and FIFO#1 hold SLOTS tokens each, so E and the IST can
// always hand on a token and the loop cannot deadlock.
//
// A: in priority order a result back from the IST (update tmax and the hit,
//    then continue or finish), a new ray into a free slot, a token from FIFO#0.
// D: the step's decision, and what a pop (skipping entries beyond tmax) would
//    find; E applies them: a pop takes the top entry, climbs to the parent when
//    the stack overflowed before, or finishes the ray.
module tni_trv #(
    parameter ARCH        = 0,    // ARCH_TWO (0), ARCH_SINGLE (1) or ARCH_PAPER (2), tni_bus.vh
    parameter EXP_W       = 8,    // triangle format (the ray as the IST sees it, hits):
    parameter MAN_W       = 23,   //   exponent and fraction bits
    parameter BOX_EXP_W   = EXP_W,   // box format (node boxes, the box tests, the stack)
    parameter BOX_MAN_W   = MAN_W,
    parameter STACK_DEPTH = 8,    // short-stack entries per ray (>= 1)
    parameter SLOTS       = 32,   // rays in flight (power of two)
    parameter DIRECTED    = 1,    // box rounding: 1 directed, 0 RNE
    parameter BOX_ULPS    = 2,    // box interval widening in ulps
    parameter BOX_STAGES  = `TNI_BOX_STAGES,    // ray-AABB pipeline stages
    parameter PACKED      = 0,    // node storage: 0 full, 1 packed (model/layout.py)
    parameter QUANT       = 0,    // two-BVH nodes quantized to k-bit counts (k > 0, packed)
    parameter STALL_SEED  = 0     // verification: random stalls on FIFO#0/#1 (0 = off)
) (
    input  wire                        clk,
    input  wire                        rst,
    input  wire [31:0]                 cfg_node_base,  // byte address of the architecture's BVH
    // new rays (FIFO#2 side)
    input  wire [RAY_BITS-1:0]         s_ray,
    input  wire                        s_ray_valid,
    output wire                        s_ray_ready,
    output reg  [SW:0]                 slots_busy,     // rays in the slots (tni_top's ray dealing)
    // node fetch through the L1 (the token rides along as user bits)
    output wire [31:0]                 node_req_addr,
    output wire [TOK_BITS-1:0]         node_req_user,
    output wire                        node_req_bypass,
    output wire                        node_req_valid,
    input  wire                        node_req_ready,
    input  wire [NODE_BITS-1:0]        node_rsp_data,
    input  wire [TOK_BITS-1:0]         node_rsp_user,
    input  wire                        node_rsp_valid,
    output wire                        node_rsp_ready,
    // intersection jobs out, results back (into FIFO#1)
    output wire [JOB_BITS+SW-1:0]      m_job,
    output wire                        m_job_valid,
    input  wire                        m_job_ready,
    input  wire [RES_BITS+SW-1:0]      s_res,
    input  wire                        s_res_valid,
    output wire                        s_res_ready,
    // finished rays
    output wire [HIT_BITS-1:0]         m_hit,
    output wire                        m_hit_valid,
    input  wire                        m_hit_ready,
    // step trace (observation only, never stalls the unit)
    output wire [TR_BITS-1:0]          tr_pass,
    output wire                        tr_pass_valid,
    output wire [TR_BITS-1:0]          tr_ist,
    output wire                        tr_ist_valid,
    // counters (tni_bus.vh CT_*; the ones a TRV does not keep are 0)
    output wire [N_CNT*32-1:0]         counters
);

localparam W   = EXP_W + MAN_W + 1;
localparam BW  = BOX_EXP_W + BOX_MAN_W + 1;
localparam SAME_FMT = BOX_EXP_W == EXP_W && BOX_MAN_W == MAN_W;   // one format for all
localparam SW  = SLOTS > 1 ? $clog2(SLOTS) : 1;
localparam D   = STACK_DEPTH;
localparam PW  = $clog2(D + 1);          // stack pointer bits (0..D)

`include "tni_layout.vh"
`include "tni_bus.vh"
`include "tni_bus_ray.vh"
localparam ST_W      = arch_st_w(ARCH);
localparam NODE_BITS = arch_node_bits(ARCH, PACKED, BOX_EXP_W + BOX_MAN_W + 1, QUANT);   // (not BW: yosys 0.23)
`include "tni_bus_tok.vh"

localparam [W-1:0] F_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};

// parameter checks: a bad value stops elaboration (every simulator and yosys)
// with the missing module's name as the message
generate
if (arch_ok(ARCH) == 0) begin : g_bad_arch
    tni_trv_ARCH_is_not_an_architecture_of_tni_bus_vh u_error ();
end
if (SLOTS < 1 || (SLOTS & (SLOTS - 1)) != 0) begin : g_bad_slots
    tni_trv_SLOTS_must_be_a_power_of_two u_error ();
end
if (STACK_DEPTH < 1 || STACK_DEPTH > 127) begin : g_bad_depth
    tni_trv_STACK_DEPTH_must_be_1_to_127 u_error ();
end
endgenerate

function [TOK_BITS-1:0] tok;
    input [SW-1:0]   slot;
    input [31:0]     node;
    input [ST_W-1:0] state;
    input [31:0]     cur;
    begin
        tok = {TOK_BITS{1'b0}};
        tok[TK_SLOT +: TK_SLOT_BITS]   = slot;
        tok[TK_NODE +: TK_NODE_BITS]   = node;
        tok[TK_STATE +: TK_STATE_BITS] = state;
        tok[TK_CUR +: TK_CUR_BITS]     = cur;
    end
endfunction

function [HIT_BITS-1:0] hit_rec;
    input [31:0]  id;
    input         hit;
    input [31:0]  prim;
    input [W-1:0] t, u, v;
    begin
        hit_rec = {HIT_BITS{1'b0}};
        hit_rec[HB_ID +: HB_ID_BITS]     = id;
        hit_rec[HB_HIT +: HB_HIT_BITS]   = hit;
        hit_rec[HB_PRIM +: HB_PRIM_BITS] = prim;
        hit_rec[HB_T +: HB_T_BITS]       = t;
        hit_rec[HB_U +: HB_U_BITS]       = u;
        hit_rec[HB_V +: HB_V_BITS]       = v;
    end
endfunction

function [TR_BITS-1:0] tr_rec;
    input [31:0] ray;
    input [2:0]  kind;
    input [31:0] node;
    input [7:0]  hits, act;
    input [31:0] next;
    input [7:0]  npop;
    begin
        tr_rec = {TR_BITS{1'b0}};
        tr_rec[TB_RAY +: TB_RAY_BITS]   = ray;
        tr_rec[TB_KIND +: TB_KIND_BITS] = kind;
        tr_rec[TB_NODE +: TB_NODE_BITS] = node;
        tr_rec[TB_HITS +: TB_HITS_BITS] = hits;
        tr_rec[TB_ACT +: TB_ACT_BITS]   = act;
        tr_rec[TB_NEXT +: TB_NEXT_BITS] = next;
        tr_rec[TB_NPOP +: TB_NPOP_BITS] = npop;
    end
endfunction

// ---------------------------------------------------------------- ray buffer
reg [31:0]     rb_id    [0:SLOTS-1];
reg            rb_any   [0:SLOTS-1];
reg            rb_ok    [0:SLOTS-1];
reg [5:0]      rb_k     [0:SLOTS-1];
reg [3*W-1:0]  rb_org   [0:SLOTS-1];
reg [3*W-1:0]  rb_dir   [0:SLOTS-1];
reg [3*BW-1:0] rb_inv   [0:SLOTS-1];   // box format: 1/dir
// a box format apart from the ray's: the planes' origins, tmin and tmax in it
// (with one format the box tests read org, tmin and tmax, and these go unused)
/* verilator lint_off UNUSEDSIGNAL */
reg [3*BW-1:0] rb_omin  [0:SLOTS-1];
reg [3*BW-1:0] rb_omax  [0:SLOTS-1];
reg [BW-1:0]   rb_btmin [0:SLOTS-1];
reg [BW-1:0]   rb_btmax [0:SLOTS-1];
/* verilator lint_on UNUSEDSIGNAL */
reg [3*W-1:0]  rb_shear [0:SLOTS-1];
reg [W-1:0]    rb_tmin  [0:SLOTS-1];
reg [W-1:0]    rb_tmax  [0:SLOTS-1];
reg            rb_hit   [0:SLOTS-1];
reg [31:0]     rb_prim  [0:SLOTS-1];
reg [W-1:0]    rb_t     [0:SLOTS-1];
reg [W-1:0]    rb_u     [0:SLOTS-1];
reg [W-1:0]    rb_v     [0:SLOTS-1];
reg [32*D-1:0] rb_sn    [0:SLOTS-1];   // stack nodes, entry 0 the oldest
reg [BW*D-1:0] rb_se    [0:SLOTS-1];   // stack entry distances (box format)
reg [PW-1:0]   rb_sp    [0:SLOTS-1];
reg            rb_ovf   [0:SLOTS-1];
reg [31:0]     rb_cnode [0:SLOTS-1];   // continuation after the IST job
reg [ST_W-1:0] rb_cst   [0:SLOTS-1];
reg [31:0]     rb_ccur  [0:SLOTS-1];
reg            rb_cshd  [0:SLOTS-1];
reg [31:0]     rb_jfirst[0:SLOTS-1];
reg [16:0]     rb_jcount[0:SLOTS-1];
reg [SLOTS-1:0] busy;

// the next new ray's slot, a register: the lowest free slot, chosen a cycle
// ahead from registers alone (the busy bits with and without this cycle's
// allocation), so that the 128-way search does not follow A's decision.  A
// slot given back becomes a candidate a cycle later.
reg [SW-1:0] free_slot;
reg          have_free;
// In logarithmic depth: the lowest 0 of b one-hot (~b & (b + 1), the adder's
// carry chain), encoded by an OR per slot bit (a priority chain over 128 slots
// was 64 gates deep).
function [SW:0] lowest_free;      // {found, slot}
    input [SLOTS-1:0] b;
    reg   [SLOTS-1:0] first;
    integer i;
    begin
        first = ~b & (b + {{(SLOTS - 1){1'b0}}, 1'b1});
        lowest_free = {~&b, {SW{1'b0}}};
        for (i = 0; i < SLOTS; i = i + 1)
            lowest_free[SW-1:0] = lowest_free[SW-1:0] | ({SW{first[i]}} & i[SW-1:0]);
    end
endfunction
wire [SLOTS-1:0] taken   = {{(SLOTS - 1){1'b0}}, have_free} << free_slot;
wire [SW:0]      next_f0 = lowest_free(busy);
wire [SW:0]      next_f1 = lowest_free(busy | taken);

wire new_ok;
tni_ray_valid_c #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_valid (
    .org(s_ray[RB_ORG +: RB_ORG_BITS]), .dir(s_ray[RB_DIR +: RB_DIR_BITS]),
    .tmin(s_ray[RB_TMIN +: RB_TMIN_BITS]), .tmax(s_ray[RB_TMAX +: RB_TMAX_BITS]), .ok(new_ok));

// ------------------------------------------------------- FIFO#0 and FIFO#1
// Each FIFO's head waits in a register stage (u_r0, u_r1), so that A decides
// from registers.  u_r1 also takes what A reads of the result's ray: the slot's
// continuation, hit record and flags cannot change while its token is in
// FIFO#1 or u_r1 (only the token's holder writes them).
wire [TOK_BITS-1:0] f0_in, f0_out, r0_tok;
wire             f0_in_valid, f0_ready, f0_valid, f0_pop, r0_valid, r0_pop;
wire [RES_BITS+SW-1:0] f1_out, r1_res;
wire             f1_valid, f1_pop, r1_valid, r1_pop;
/* verilator lint_off UNUSEDSIGNAL */
wire [SW:0]      f0_count, f1_count;
/* verilator lint_on UNUSEDSIGNAL */

tni_fifo #(.WIDTH(TOK_BITS), .DEPTH(SLOTS < 2 ? 2 : SLOTS), .STALL_SEED(STALL_SEED)) u_fifo0 (
    .clk(clk), .rst(rst), .s_data(f0_in), .s_valid(f0_in_valid), .s_ready(f0_ready),
    .m_data(f0_out), .m_valid(f0_valid), .m_ready(f0_pop), .count(f0_count));
tni_stage #(.WIDTH(TOK_BITS)) u_r0 (
    .clk(clk), .rst(rst), .s_data(f0_out), .s_valid(f0_valid), .s_ready(f0_pop),
    .m_data(r0_tok), .m_valid(r0_valid), .m_ready(r0_pop));
tni_fifo #(.WIDTH(RES_BITS + SW), .DEPTH(SLOTS < 2 ? 2 : SLOTS),
           .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + 1)) u_fifo1 (
    .clk(clk), .rst(rst), .s_data(s_res), .s_valid(s_res_valid), .s_ready(s_res_ready),
    .m_data(f1_out), .m_valid(f1_valid), .m_ready(f1_pop), .count(f1_count));

localparam R1_BITS = RES_BITS + SW + 4 + 5 * 32 + ST_W + 17 + 3 * W;
wire [SW-1:0]   f1_slot = f1_out[RES_BITS +: SW];
wire            a1_any, a1_cshd, a1_ovf, a1_had;
wire [31:0]     a1_id, a1_cnode, a1_ccur, a1_jfirst, a1_prim0;
wire [ST_W-1:0] a1_cst;
wire [16:0]     a1_cnt;
wire [W-1:0]    a1_t0, a1_u0, a1_v0;
tni_stage #(.WIDTH(R1_BITS)) u_r1 (
    .clk(clk), .rst(rst),
    .s_data({f1_out, rb_any[f1_slot], rb_cshd[f1_slot], rb_ovf[f1_slot], rb_id[f1_slot],
             rb_cnode[f1_slot], rb_ccur[f1_slot], rb_jfirst[f1_slot], rb_cst[f1_slot],
             rb_jcount[f1_slot], rb_hit[f1_slot], rb_prim[f1_slot], rb_t[f1_slot],
             rb_u[f1_slot], rb_v[f1_slot]}),
    .s_valid(f1_valid), .s_ready(f1_pop),
    .m_data({r1_res, a1_any, a1_cshd, a1_ovf, a1_id, a1_cnode, a1_ccur, a1_jfirst, a1_cst,
             a1_cnt, a1_had, a1_prim0, a1_t0, a1_u0, a1_v0}),
    .m_valid(r1_valid), .m_ready(r1_pop));

// ---------------------------------------------------------------- stage A
wire [SW-1:0] a1_slot  = r1_res[RES_BITS +: SW];
wire          a1_found = r1_res[XB_FOUND];
wire [31:0]   a1_prim  = r1_res[XB_PRIM +: XB_PRIM_BITS];
wire [W-1:0]  a1_t     = r1_res[XB_T +: XB_T_BITS];
wire [W-1:0]  a1_u     = r1_res[XB_U +: XB_U_BITS];
wire [W-1:0]  a1_v     = r1_res[XB_V +: XB_V_BITS];
wire          a1_shd   = (a1_found && a1_any) || a1_cshd;
// the hit's distance as the box tests' tmax: rounded up into the box format, so
// that no box the hit's own distance reaches is culled (the same value when the
// formats are equal)
wire [BW-1:0] a1_bt;
generate
if (SAME_FMT) begin : g_bt_same
    assign a1_bt = a1_t;
end else begin : g_bt_cvt
    tni_fpc_cvt #(.EXP_W(EXP_W), .MAN_W(MAN_W), .OUT_EXP_W(BOX_EXP_W), .OUT_MAN_W(BOX_MAN_W))
        u_bt (.x(a1_t), .rm(RM_RUP), .y(a1_bt));
end
endgenerate

wire hit_qa_ready;                      // A's finished rays (shadow rays done at the IST)
wire a1_wants_pipe = r1_valid && !a1_shd;
wire a1_shd_go     = r1_valid && a1_shd && hit_qa_ready;
// A new ray goes before FIFO#0 while a slot is free: the buffer then stays full
// and the rays in flight hide the memory and IST latency.  FIFO#0 is never
// starved for long: every new ray takes a slot.
wire pick_r1  = a1_wants_pipe;
wire pick_new = !pick_r1 && s_ray_valid && have_free;
// A holds its choice while u_a0 refuses it (the valid/ready rule on A's stream):
// the source offered at a refused edge is offered again, a new ray with the same
// slot (free_slot holds, and only A takes slots).  The held source is still there:
// r1 and r0 are register stages popped only on the transfer, and the new ray's
// stream keeps the rule.
reg       a_wait;        // A's offer was refused at the last edge
reg [1:0] a_wait_src;    // what it offered: 2 r1, 1 a new ray, 0 r0
wire sel_r1  = a_wait ? a_wait_src == 2'd2 : pick_r1;
wire sel_new = a_wait ? a_wait_src == 2'd1 && s_ray_valid : pick_new;
wire sel_r0  = a_wait ? a_wait_src == 2'd0 : !pick_r1 && !pick_new && r0_valid;

// A's token waits a cycle in a register stage (u_a0) before the step computes
// its fetch address from it (the single pipeline's reads the slot's child), and
// the node request leaves through a register slice (u_areq): the L1's lookup
// starts from registers
wire   a_ready;
wire   a_valid        = sel_r1 || sel_r0 || sel_new;
assign s_ray_ready    = (a_wait ? a_wait_src == 2'd1 : !a1_wants_pipe && have_free) && a_ready;
assign r1_pop         = (sel_r1 && a_ready) || a1_shd_go;
assign r0_pop         = sel_r0 && a_ready;
wire   new_fire       = sel_new && a_ready;
always @(posedge clk) begin
    a_wait <= a_valid && !a_ready;
    if (!a_wait) a_wait_src <= sel_r1 ? 2'd2 : sel_new ? 2'd1 : 2'd0;
    if (rst) a_wait <= 1'b0;
end

wire [TOK_BITS-1:0] tok_r1  = tok(a1_slot, a1_cnode, a1_cst, a1_ccur);
wire [TOK_BITS-1:0] tok_new = tok(free_slot, 32'd0, {ST_W{1'b0}}, TNI_NULL);
wire [TOK_BITS-1:0] tok_a   = sel_r1 ? tok_r1 : sel_r0 ? r0_tok : tok_new;
wire [TOK_BITS-1:0] a0_tok;
wire                a0_valid, a0_ready;
tni_stage #(.WIDTH(TOK_BITS)) u_a0 (
    .clk(clk), .rst(rst), .s_data(tok_a), .s_valid(a_valid), .s_ready(a_ready),
    .m_data(a0_tok), .m_valid(a0_valid), .m_ready(a0_ready));
wire [31:0]         a_addr;
wire                a_bypass;
tni_skid #(.WIDTH(32 + 1 + TOK_BITS)) u_areq (
    .clk(clk), .rst(rst),
    .s_data({a_addr, a_bypass, a0_tok}), .s_valid(a0_valid), .s_ready(a0_ready),
    .m_data({node_req_addr, node_req_bypass, node_req_user}), .m_valid(node_req_valid),
    .m_ready(node_req_ready));

// IST step trace; r_bt: the step says whether the continuation is a backtrack pass
wire        r_bt;
wire [7:0]  a1_act = (a1_shd ? A_SHD : 8'd0) | (a1_found ? A_HIT : 8'd0)
                   | ((r_bt && !a1_shd) ? A_BT : 8'd0);
assign tr_ist_valid = r1_pop;
assign tr_ist = tr_rec(a1_id, K_IST, a1_jfirst, (a1_cnt > 17'd127) ? 8'd127 : a1_cnt[7:0],
                       a1_act, a1_shd ? TNI_NULL : a1_cnode, 8'd0);

// ------------------------------------------------ stages C and D: the step
// the node and the ray's box-test fields enter C through a register slice
// (u_cin): the ray buffer's read and the L1's data have a cycle of their own.
// The slot's fields cannot change while its token waits there (only the
// token's holder writes them).
// With one format the box test reads the ray's own origin (for both planes),
// tmin and tmax; apart, the box-format copies.
localparam C_BITS = NODE_BITS + TOK_BITS + (SAME_FMT ? 2 : 3) * 3 * BW + 2 * BW;
wire [SW-1:0]        r_slot = node_rsp_user[TK_SLOT +: TK_SLOT_BITS];
wire [NODE_BITS-1:0] c_data;
wire [TOK_BITS-1:0]  c_tok;
wire [3*BW-1:0]      c_omin, c_omax, c_inv;
wire [BW-1:0]        c_tmin, c_tmax;
wire                 c_valid, c_ready;
wire [C_BITS-1:0]    c_in, c_out;
generate
if (SAME_FMT) begin : g_cin_one
    assign c_in = {node_rsp_data, node_rsp_user, rb_org[r_slot], rb_inv[r_slot], rb_tmin[r_slot],
                   rb_tmax[r_slot]};
    assign {c_data, c_tok, c_omin, c_inv, c_tmin, c_tmax} = c_out;
    assign c_omax = c_omin;
end else begin : g_cin_apart
    assign c_in = {node_rsp_data, node_rsp_user, rb_omin[r_slot], rb_omax[r_slot], rb_inv[r_slot],
                   rb_btmin[r_slot], rb_btmax[r_slot]};
    assign {c_data, c_tok, c_omin, c_omax, c_inv, c_tmin, c_tmax} = c_out;
end
endgenerate
tni_skid #(.WIDTH(C_BITS)) u_cin (
    .clk(clk), .rst(rst),
    .s_data(c_in), .s_valid(node_rsp_valid), .s_ready(node_rsp_ready),
    .m_data(c_out), .m_valid(c_valid), .m_ready(c_ready));

wire [TOK_BITS-1:0] d_tok;
wire                d_valid, d_ready;
wire [31:0]         s_node, s_cur, s_jfirst, s_push_node, s_pop_par, s_next;
wire [ST_W-1:0]     s_state, s_bt_state;
wire [16:0]         s_jcount;
wire                s_ist, s_shd, s_push, s_pop;
wire [BW-1:0]       s_push_entry;
wire [7:0]          s_act, s_hits;
wire [2:0]          s_kind;
wire [N_CNT-1:0]    s_cnt;

wire [SW-1:0] d_slot = d_tok[TK_SLOT +: TK_SLOT_BITS];

// every step module has the ports of tni_step_ports.vh
`define TNI_STEP_PARAMS .EXP_W(BOX_EXP_W), .MAN_W(BOX_MAN_W), .SLOTS(SLOTS), .DIRECTED(DIRECTED), \
                        .BOX_ULPS(BOX_ULPS), .BOX_STAGES(BOX_STAGES), .PACKED(PACKED), \
                        .QUANT(QUANT)
`define TNI_STEP_PORTS .clk(clk), .rst(rst), .cfg_node_base(cfg_node_base), \
    .a_tok(a0_tok), .a_addr(a_addr), .a_bypass(a_bypass), \
    .new_fire(new_fire), .new_slot(free_slot), \
    .c_data(c_data), .c_tok(c_tok), .c_valid(c_valid), .c_ready(c_ready), \
    .c_org_min(c_omin), .c_org_max(c_omax), .c_inv(c_inv), .c_tmin(c_tmin), .c_tmax(c_tmax), \
    .d_tok(d_tok), .d_valid(d_valid), .d_ready(d_ready), .d_ok(rb_ok[d_slot]), \
    .d_node_n(s_node), .d_state_n(s_state), .d_cur_n(s_cur), \
    .d_ist(s_ist), .d_jfirst(s_jfirst), .d_jcount(s_jcount), .d_shd(s_shd), .d_act(s_act), \
    .d_push(s_push), .d_push_node(s_push_node), .d_push_entry(s_push_entry), \
    .d_pop(s_pop), .d_pop_par(s_pop_par), .d_bt_state(s_bt_state), \
    .d_kind(s_kind), .d_hits(s_hits), .d_next(s_next), .d_cnt(s_cnt), \
    .r_state(a1_cst), .r_bt(r_bt)
generate
if (ARCH == ARCH_SINGLE) begin : g_step
    tni_step_single #(`TNI_STEP_PARAMS) u_step (`TNI_STEP_PORTS);
end else if (ARCH == ARCH_PAPER) begin : g_step
    tni_step_paper #(`TNI_STEP_PARAMS) u_step (`TNI_STEP_PORTS);
end else begin : g_step
    tni_step_two #(`TNI_STEP_PARAMS) u_step (`TNI_STEP_PORTS);
end
endgenerate
`undef TNI_STEP_PARAMS
`undef TNI_STEP_PORTS

// ------------------------------------------------ stage D: what a pop finds
// A pop's search reads the ray's stack alone, not the pass's decision: it runs
// at D beside the step, and both wait in a register stage (u_e) for E, which
// applies them.  The slot's stack, tmax and flags cannot change between D and
// E (only this token's E writes them).
// the pop skips entries beyond the box format's tmax
wire [BW-1:0]   d_btmax;
generate
if (SAME_FMT) begin : g_pop_one
    assign d_btmax = rb_tmax[d_slot];
end else begin : g_pop_apart
    assign d_btmax = rb_btmax[d_slot];
end
endgenerate
wire            d_found, d_full;
wire [31:0]     d_fnode;
wire [7:0]      d_npop;
wire [PW-1:0]   d_psp;
tni_stack_pop #(.EXP_W(BOX_EXP_W), .MAN_W(BOX_MAN_W), .DEPTH(D)) u_pop (
    .sn(rb_sn[d_slot]), .se(rb_se[d_slot]), .sp(rb_sp[d_slot]), .tmax(d_btmax),
    .found(d_found), .node(d_fnode), .pop_sp(d_psp), .npop(d_npop), .full(d_full));

localparam E_BITS = TOK_BITS + 7 * 32 + 2 * ST_W + 17 + 7 + BW + 3 * 8 + 3 + N_CNT + 2 * PW;
/* verilator lint_off UNUSEDSIGNAL */   // E reads the token's slot and node
wire [TOK_BITS-1:0] e_tok;
/* verilator lint_on UNUSEDSIGNAL */
wire [31:0]         e_node_s, e_cur_s, e_jfirst, e_push_node, e_pop_par, e_next_s, e_fnode;
wire [ST_W-1:0]     e_state_s, e_bt_state;
wire [16:0]         e_jcount;
wire                e_ist, e_shd_s, e_push, e_pop, e_found, e_full, e_ovf;
wire [BW-1:0]       e_push_entry;
wire [7:0]          e_act_s, e_hits, e_npop;
wire [2:0]          e_kind;
wire [N_CNT-1:0]    e_cnt;
wire [PW-1:0]       e_sp, e_psp;
wire                e_valid, e_ready;
tni_stage #(.WIDTH(E_BITS)) u_e (
    .clk(clk), .rst(rst),
    .s_data({d_tok, s_node, s_cur, s_jfirst, s_push_node, s_pop_par, s_next, d_fnode,
             s_state, s_bt_state, s_jcount, s_ist, s_shd, s_push, s_pop, d_found, d_full,
             rb_ovf[d_slot], s_push_entry, s_act, s_hits, d_npop, s_kind, s_cnt,
             rb_sp[d_slot], d_psp}),
    .s_valid(d_valid), .s_ready(d_ready),
    .m_data({e_tok, e_node_s, e_cur_s, e_jfirst, e_push_node, e_pop_par, e_next_s, e_fnode,
             e_state_s, e_bt_state, e_jcount, e_ist, e_shd_s, e_push, e_pop, e_found, e_full,
             e_ovf, e_push_entry, e_act_s, e_hits, e_npop, e_kind, e_cnt, e_sp, e_psp}),
    .m_valid(e_valid), .m_ready(e_ready));

// ------------------------------------------------ stage E: the pass completed
wire [SW-1:0] e_slot = e_tok[TK_SLOT +: TK_SLOT_BITS];
wire [31:0]   e_node = e_tok[TK_NODE +: TK_NODE_BITS];
wire          e_fire = e_valid && e_ready;

wire [32*D-1:0] n_sn;
wire [BW*D-1:0] n_se;
wire [PW-1:0]   n_sp;
wire            n_ovf;
tni_stack_next #(.EXP_W(BOX_EXP_W), .MAN_W(BOX_MAN_W), .DEPTH(D)) u_stack (
    .sn(rb_sn[e_slot]), .se(rb_se[e_slot]), .sp(e_sp), .ovf(e_ovf),
    .push(e_push), .push_node(e_push_node), .push_entry(e_push_entry), .full(e_full),
    .pop(e_pop), .pop_sp(e_psp), .n_sn(n_sn), .n_se(n_se), .n_sp(n_sp), .n_ovf(n_ovf));

// the step's decision, completed by its pop:
//   entry found         visit it (state 0: a first visit)
//   none, overflowed    climb to the step's parent in its backtrack state
//   none                the ray is done
reg [31:0]     n_node, n_cur, n_next;
reg [ST_W-1:0] n_state;
reg            shd;
reg [7:0]      act, npop;
always @* begin
    n_node  = e_node_s;
    n_state = e_state_s;
    n_cur   = e_cur_s;
    n_next  = e_next_s;
    shd     = e_shd_s;
    act     = e_act_s;
    npop    = 8'd0;
    if (e_push)
        act = act | A_PUSH | (e_full ? A_DROP : 8'd0);
    if (e_pop) begin
        act  = act | A_POP;
        npop = e_npop;
        if (e_found) begin
            n_node  = e_fnode;
            n_state = {ST_W{1'b0}};
            n_cur   = TNI_NULL;
            n_next  = e_fnode;
        end else if (e_ovf && e_pop_par != TNI_NULL) begin
            n_node  = e_pop_par;
            n_state = e_bt_state;
            n_cur   = e_node;
            n_next  = e_pop_par;
            act     = act | A_BT;
        end else begin
            shd    = 1'b1;
            act    = act | A_SHD;
            n_next = TNI_NULL;
        end
    end
    if (e_ist) act = act | A_IST;
end

wire e_to_hit = shd && !e_ist;
wire hit_qd_ready;
assign e_ready    = e_ist ? job_q_ready : e_to_hit ? hit_qd_ready : f0_ready;

assign f0_in       = tok(e_slot, n_node, n_state, n_cur);
assign f0_in_valid = e_valid && !e_ist && !e_to_hit;

assign tr_pass_valid = e_fire;
assign tr_pass = tr_rec(rb_id[e_slot], e_kind, e_node, e_hits, act, n_next, npop);

// jobs wait in a FIFO of SLOTS entries: E never stalls on a busy IST, so rays
// that do not need it keep traversing
reg [JOB_BITS-1:0] job_e;
always @* begin
    job_e = {JOB_BITS{1'b0}};
    job_e[JB_RAY + JR_ORG +: JR_ORG_BITS]     = rb_org[e_slot];
    job_e[JB_RAY + JR_DIR +: JR_DIR_BITS]     = rb_dir[e_slot];
    job_e[JB_RAY + JR_K +: JR_K_BITS]         = rb_k[e_slot];
    job_e[JB_RAY + JR_SHEAR +: JR_SHEAR_BITS] = rb_shear[e_slot];
    job_e[JB_RAY + JR_TMIN +: JR_TMIN_BITS]   = rb_tmin[e_slot];
    job_e[JB_RAY + JR_TMAX +: JR_TMAX_BITS]   = rb_tmax[e_slot];
    job_e[JB_RAY + JR_HAS +: JR_HAS_BITS]     = rb_hit[e_slot];
    job_e[JB_RAY + JR_ANY +: JR_ANY_BITS]     = rb_any[e_slot];
    job_e[JB_LIST + JL_FIRST +: JL_FIRST_BITS] = e_jfirst;
    job_e[JB_LIST + JL_COUNT +: JL_COUNT_BITS] = e_jcount;
end
wire job_q_ready;
/* verilator lint_off UNUSEDSIGNAL */
wire [SW:0] job_q_count;
/* verilator lint_on UNUSEDSIGNAL */
tni_fifo #(.WIDTH(JOB_BITS + SW), .DEPTH(SLOTS < 2 ? 2 : SLOTS)) u_jobq (
    .clk(clk), .rst(rst), .s_data({e_slot, job_e}), .s_valid(e_valid && e_ist),
    .s_ready(job_q_ready),
    .m_data(m_job), .m_valid(m_job_valid), .m_ready(m_job_ready), .count(job_q_count));

// ------------------------------------------------------------ hit output
wire [HIT_BITS-1:0] hit_e = hit_rec(rb_id[e_slot], rb_hit[e_slot], rb_prim[e_slot],
                                    rb_t[e_slot], rb_u[e_slot], rb_v[e_slot]);
wire [HIT_BITS-1:0] hit_a = a1_found ? hit_rec(a1_id, 1'b1, a1_prim, a1_t, a1_u, a1_v)
                                     : hit_rec(a1_id, a1_had, a1_prim0, a1_t0, a1_u0, a1_v0);
// E's and A's finished rays each have a queue, merged at the output: neither
// stage waits for the other's decision
/* verilator lint_off UNUSEDSIGNAL */
wire [2:0] hit_qd_count, hit_qa_count;
wire       hit_idx;
/* verilator lint_on UNUSEDSIGNAL */
wire [HIT_BITS-1:0] hq_d, hq_a;
wire                hq_d_valid, hq_a_valid, hq_d_ready, hq_a_ready;
tni_fifo #(.WIDTH(HIT_BITS), .DEPTH(4)) u_hitq_d (
    .clk(clk), .rst(rst), .s_data(hit_e), .s_valid(e_valid && e_to_hit), .s_ready(hit_qd_ready),
    .m_data(hq_d), .m_valid(hq_d_valid), .m_ready(hq_d_ready), .count(hit_qd_count));
tni_fifo #(.WIDTH(HIT_BITS), .DEPTH(4)) u_hitq_a (
    .clk(clk), .rst(rst), .s_data(hit_a), .s_valid(a1_shd_go), .s_ready(hit_qa_ready),
    .m_data(hq_a), .m_valid(hq_a_valid), .m_ready(hq_a_ready), .count(hit_qa_count));
tni_arb #(.N(2), .WIDTH(HIT_BITS)) u_hit_arb (
    .clk(clk), .rst(rst), .s_data({hq_a, hq_d}), .s_valid({hq_a_valid, hq_d_valid}),
    .s_ready({hq_a_ready, hq_d_ready}), .m_data(m_hit), .m_index(hit_idx),
    .m_valid(m_hit_valid), .m_ready(m_hit_ready));

// ------------------------------------------------------------ state update
wire e_free = e_fire && e_to_hit;
wire a_free = a1_shd_go;

always @(posedge clk) begin
    if (new_fire) begin
        rb_id[free_slot]    <= s_ray[RB_ID +: RB_ID_BITS];
        rb_any[free_slot]   <= s_ray[RB_ANY];
        rb_ok[free_slot]    <= new_ok;
        rb_k[free_slot]     <= s_ray[RB_K +: RB_K_BITS];
        rb_org[free_slot]   <= s_ray[RB_ORG +: RB_ORG_BITS];
        rb_dir[free_slot]   <= s_ray[RB_DIR +: RB_DIR_BITS];
        rb_inv[free_slot]   <= s_ray[RB_INV +: RB_INV_BITS];
        rb_shear[free_slot] <= s_ray[RB_SHEAR +: RB_SHEAR_BITS];
        rb_tmin[free_slot]  <= s_ray[RB_TMIN +: RB_TMIN_BITS];
        rb_tmax[free_slot]  <= s_ray[RB_TMAX +: RB_TMAX_BITS];
        if (!SAME_FMT) begin
            rb_omin[free_slot]  <= s_ray[RB_BORG_MIN +: RB_BORG_MIN_BITS];
            rb_omax[free_slot]  <= s_ray[RB_BORG_MAX +: RB_BORG_MAX_BITS];
            rb_btmin[free_slot] <= s_ray[RB_BTMIN +: RB_BTMIN_BITS];
            rb_btmax[free_slot] <= s_ray[RB_BTMAX +: RB_BTMAX_BITS];
        end
        rb_hit[free_slot]   <= 1'b0;
        rb_prim[free_slot]  <= TNI_NULL;
        rb_t[free_slot]     <= F_INF;
        rb_u[free_slot]     <= {W{1'b0}};
        rb_v[free_slot]     <= {W{1'b0}};
        rb_sp[free_slot]    <= {PW{1'b0}};
        rb_ovf[free_slot]   <= 1'b0;
    end
    // a result back from the IST
    if (r1_pop && a1_found) begin
        rb_hit[a1_slot]  <= 1'b1;
        rb_prim[a1_slot] <= a1_prim;
        rb_t[a1_slot]    <= a1_t;
        rb_u[a1_slot]    <= a1_u;
        rb_v[a1_slot]    <= a1_v;
        if (!a1_any) begin
            rb_tmax[a1_slot]  <= a1_t;
            if (!SAME_FMT) rb_btmax[a1_slot] <= a1_bt;
        end
    end
    if (e_fire) begin
        rb_sn[e_slot]  <= n_sn;
        rb_se[e_slot]  <= n_se;
        rb_sp[e_slot]  <= n_sp;
        rb_ovf[e_slot] <= n_ovf;
        if (e_ist) begin
            rb_cnode[e_slot]  <= n_node;
            rb_cst[e_slot]    <= n_state;
            rb_ccur[e_slot]   <= n_cur;
            rb_cshd[e_slot]   <= shd;
            rb_jfirst[e_slot] <= e_jfirst;
            rb_jcount[e_slot] <= e_jcount;
        end
    end
    // slots: taken by a new ray, given back when a ray leaves (two can leave a cycle)
    if (new_fire) busy[free_slot] <= 1'b1;
    if (e_free)   busy[e_slot]    <= 1'b0;
    if (a_free)   busy[a1_slot]   <= 1'b0;
    slots_busy <= slots_busy + {{SW{1'b0}}, new_fire} - {{SW{1'b0}}, e_free} - {{SW{1'b0}}, a_free};
    if (new_fire)
        {have_free, free_slot} <= next_f1;
    else if (!(sel_new && !a_ready))   // a refused new ray keeps its slot
        {have_free, free_slot} <= next_f0;
    if (rst) begin
        busy       <= {SLOTS{1'b0}};
        slots_busy <= {(SW + 1){1'b0}};
        have_free  <= 1'b1;
        free_slot <= {SW{1'b0}};
    end
end

// ------------------------------------------------------------ counters
// per pass: the step's own (e_cnt) and the stack's and jobs'; per ray leaving
/* verilator lint_off UNUSEDSIGNAL */   // only the KEEP entries count
reg [N_CNT-1:0] inc_e;
/* verilator lint_on UNUSEDSIGNAL */
always @* begin
    inc_e = e_cnt;
    inc_e[CT_PUSHES]      = e_push;
    inc_e[CT_POPS]        = e_pop && e_found;
    inc_e[CT_STACK_DROPS] = e_push && e_full;
    inc_e[CT_IST_JOBS]    = e_ist;
end
localparam [N_CNT-1:0] KEEP = arch_counters(ARCH);
genvar ci;
generate
for (ci = 0; ci < N_CNT; ci = ci + 1) begin : g_cnt
    if (KEEP[ci]) begin : g_keep
        wire [1:0] add = ci == CT_RAYS_DONE ? {1'b0, e_free} + {1'b0, a_free}
                       : ci == CT_RAYS_OVERFLOWED ? {1'b0, e_free && n_ovf}
                                                    + {1'b0, a_free && a1_ovf}
                       : {1'b0, e_fire && inc_e[ci]};
        // the event comes late in the cycle: select among sums made from c alone
        reg  [31:0] c;
        wire [31:0] c1 = c + 32'd1;
        wire [31:0] c2 = c + 32'd2;
        always @(posedge clk) begin
            if (add == 2'd2)      c <= c2;
            else if (add == 2'd1) c <= c1;
            if (rst) c <= 32'd0;
        end
        assign counters[ci*32 +: 32] = c;
`ifdef TNI_CHECKS
        always @*   // a counter never wraps
            if (!rst) assert (add == 2'd0 || c <= 32'hFFFF_FFFF - {30'd0, add});
`endif
    end else begin : g_zero
        assign counters[ci*32 +: 32] = 32'd0;
    end
end
endgenerate

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// The loop's invariants.  A slot's token is in one place at a time: between A
// and E (f_pipe), at the IST (f_ist: E's job to A's result), or waiting in
// FIFO#0 and u_r0 (neither).  A new ray takes a free slot, a ray leaves once,
// from a busy slot, and slots_busy counts the busy slots.  FIFO#0, FIFO#1 and the job FIFO hold SLOTS tokens each, so
// they always have room.  A new ray and E never write one slot in a cycle.
// Every IST job has at least one triangle (a leaf's count is > 0: 0 marks an
// inner node).
wire f_reset_done;
tni_f_reset f_r (.clk(clk), .rst(rst), .done(f_reset_done));
reg  [SLOTS-1:0] f_pipe, f_ist;
wire [SW-1:0]    f_a_slot = tok_a[TK_SLOT +: TK_SLOT_BITS];
wire             f_a_fire = a_valid && a_ready;
always @(posedge clk) begin
    if (e_fire)           f_pipe[e_slot] <= 1'b0;
    if (f_a_fire)         f_pipe[f_a_slot] <= 1'b1;
    if (r1_pop)           f_ist[a1_slot] <= 1'b0;
    if (e_fire && e_ist)  f_ist[e_slot] <= 1'b1;
    if (rst) begin
        f_pipe <= {SLOTS{1'b0}};
        f_ist  <= {SLOTS{1'b0}};
    end
end
always @*
    if (f_reset_done && !rst) begin
        if (f_a_fire) begin
            assert (!f_pipe[f_a_slot]);
            if (sel_r1)  assert (f_ist[f_a_slot] && busy[f_a_slot]);
            if (sel_new) assert (!busy[f_a_slot]);
            if (sel_r0)  assert (busy[f_a_slot] && !f_ist[f_a_slot]);
        end
        if (e_fire) assert (f_pipe[e_slot] && busy[e_slot] && !f_ist[e_slot]);
        if (a1_shd_go) assert (f_ist[a1_slot] && busy[a1_slot]);
        if (e_free && a_free) assert (e_slot != a1_slot);
        if (new_fire && e_fire) assert (free_slot != e_slot);
        if (have_free) assert (!busy[free_slot]);
        assert (slots_busy == $countones(busy));
        if (f0_in_valid) assert (f0_ready);
        if (s_res_valid) assert (s_res_ready);
        if (e_valid && e_ist) assert (job_q_ready && e_jcount != 17'd0);
    end
`endif

endmodule

`resetall
