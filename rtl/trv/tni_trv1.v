// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Single-pipeline traversal unit (TRV), the paper's baseline (DESIGN section 5);
// rules in docs/traversal.md, step for step the same as model/traverse.py
// single_pipeline().
//
//   FIFO#2 (s_ray) ──┐
//   FIFO#1 (s_res) ──┼─► A: arbiter ─► node L1 ─► C: ray-AABB ─► D: next state ─┬─► FIFO#0
//   FIFO#0 ──────────┘   (ray buffer)  (32-byte                                 ├─► m_job (IST)
//                                       classic nodes)                          └─► m_hit (SHD)
//
// The same machine as tni_trv2 with one ray-AABB unit over the classic BVH: a
// ray passes the whole pipeline once per state, and its token carries the
// state.
//   TRV   fetch the node: leaf test, child and parent pointers (the very first
//         pass also tests the root's own box; a miss ends the ray).  A leaf goes
//         to the IST and pops at the bottom of this pass.
//   LCHD  fetch the left child, test its box.
//   RCHD  fetch the right child (left + 1), test its box.
//   POST  near child first and push the far one, the one hit child, or pop.
//         It needs no record and passes the L1 without a lookup; a backtrack
//         POST fetches its node for the parent pointer it may climb to.
// The hits and entry distances of LCHD and RCHD wait in the ray buffer for POST.
//
// Backtracking (short stack) is LCHD, RCHD, POST at p = parent(cur).  p's left
// child is cur's left sibling: the classic layout puts left children at odd
// indices (root alone at 0), so it is (cur - 1) | 1 and needs no fetch of p.
module tni_trv1 #(
    parameter EXP_W       = 8,    // exponent bits
    parameter MAN_W       = 23,   // fraction bits
    parameter STACK_DEPTH = 8,    // short-stack entries per ray (>= 1)
    parameter SLOTS       = 32,   // rays in flight (power of two)
    parameter DIRECTED    = 1,    // box rounding: 1 directed, 0 RNE
    parameter BOX_ULPS    = 2,    // box interval widening in ulps
    parameter BOX_STAGES  = 2,    // ray-AABB pipeline stages
    parameter STALL_SEED  = 0     // verification: random stalls on FIFO#0/#1 (0 = off)
) (
    input  wire                        clk,
    input  wire                        rst,
    input  wire [31:0]                 cfg_classic_base,  // byte address of the classic BVH
    // new rays (FIFO#2 side)
    input  wire [RAY_BITS-1:0]         s_ray,
    input  wire                        s_ray_valid,
    output wire                        s_ray_ready,
    // node fetch through the L1 (the token rides along as user bits)
    output wire [31:0]                 node_req_addr,
    output wire [TOK_W-1:0]            node_req_user,
    output wire                        node_req_bypass,
    output wire                        node_req_valid,
    input  wire                        node_req_ready,
    input  wire [255:0]                node_rsp_data,
    input  wire [TOK_W-1:0]            node_rsp_user,
    input  wire                        node_rsp_valid,
    output wire                        node_rsp_ready,
    // intersection jobs out, results back (into FIFO#1)
    output wire [JOB_CORE+SW-1:0]      m_job,
    output wire                        m_job_valid,
    input  wire                        m_job_ready,
    input  wire [RES_CORE+SW-1:0]      s_res,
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
    // counters (tni_bus.vh C_*)
    output wire [C_TRV_N*32-1:0]       counters
);

localparam W   = EXP_W + MAN_W + 1;
localparam SW  = SLOTS > 1 ? $clog2(SLOTS) : 1;
localparam D   = STACK_DEPTH;
localparam PW  = $clog2(D + 1);          // stack pointer bits (0..D)
localparam TOK_W  = SW + 32 + 2 + 1 + 32; // {slot, node, state, backtrack, cur}
localparam META_W = 32 + 8 + 32;          // {child, count, parent}

`include "tni_layout.vh"
`include "tni_bus.vh"

localparam [W-1:0] F_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
localparam [1:0] ST_TRV = 2'd0, ST_LCHD = 2'd1, ST_RCHD = 2'd2, ST_POST = 2'd3;

// ---------------------------------------------------------------- ray buffer
reg [31:0]    rb_id    [0:SLOTS-1];
reg           rb_any   [0:SLOTS-1];
reg           rb_ok    [0:SLOTS-1];
reg [5:0]     rb_k     [0:SLOTS-1];
reg [3*W-1:0] rb_org   [0:SLOTS-1];
reg [3*W-1:0] rb_dir   [0:SLOTS-1];
reg [3*W-1:0] rb_inv   [0:SLOTS-1];
reg [3*W-1:0] rb_shear [0:SLOTS-1];
reg [W-1:0]   rb_tmin  [0:SLOTS-1];
reg [W-1:0]   rb_tmax  [0:SLOTS-1];
reg           rb_hit   [0:SLOTS-1];
reg [31:0]    rb_prim  [0:SLOTS-1];
reg [W-1:0]   rb_t     [0:SLOTS-1];
reg [W-1:0]   rb_u     [0:SLOTS-1];
reg [W-1:0]   rb_v     [0:SLOTS-1];
reg [32*D-1:0] rb_sn   [0:SLOTS-1];   // stack nodes, entry 0 the oldest
reg [W*D-1:0] rb_se    [0:SLOTS-1];   // stack entry distances
reg [PW-1:0]  rb_sp    [0:SLOTS-1];
reg           rb_ovf   [0:SLOTS-1];
reg           rb_first [0:SLOTS-1];   // the next TRV pass is the ray's first (root box)
reg [31:0]    rb_child [0:SLOTS-1];   // left child of the node the ray is at
reg [31:0]    rb_par   [0:SLOTS-1];   // parent of that node (from its TRV pass)
reg           rb_hl    [0:SLOTS-1];   // LCHD / RCHD results for POST
reg           rb_hr    [0:SLOTS-1];
reg [W-1:0]   rb_tl    [0:SLOTS-1];
reg [W-1:0]   rb_tr    [0:SLOTS-1];
reg [31:0]    rb_cnode [0:SLOTS-1];   // continuation after the IST job
reg [1:0]     rb_cst   [0:SLOTS-1];
reg           rb_cmode [0:SLOTS-1];
reg [31:0]    rb_ccur  [0:SLOTS-1];
reg           rb_cshd  [0:SLOTS-1];
reg [31:0]    rb_jfirst[0:SLOTS-1];
reg [16:0]    rb_jcount[0:SLOTS-1];
reg [SLOTS-1:0] busy;

// lowest free slot
reg [SW-1:0] free_slot;
reg          have_free;
integer      fs;
always @* begin
    free_slot = {SW{1'b0}};
    have_free = 1'b0;
    for (fs = SLOTS - 1; fs >= 0; fs = fs - 1)
        if (!busy[fs]) begin
            free_slot = fs[SW-1:0];
            have_free = 1'b1;
        end
end

wire new_ok;
tni_ray_valid_c #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_valid (
    .org(s_ray[RB_ORG +: 3*W]), .dir(s_ray[RB_DIR +: 3*W]),
    .tmin(s_ray[RB_TMIN +: W]), .tmax(s_ray[RB_TMAX +: W]), .ok(new_ok));

// ------------------------------------------------------- FIFO#0 and FIFO#1
wire [TOK_W-1:0] f0_in, f0_out;
wire             f0_in_valid, f0_ready, f0_valid, f0_pop;
wire [RES_CORE+SW-1:0] f1_out;
wire             f1_valid, f1_pop;
/* verilator lint_off UNUSEDSIGNAL */
wire [SW:0]      f0_count, f1_count;
/* verilator lint_on UNUSEDSIGNAL */

tni_fifo #(.WIDTH(TOK_W), .DEPTH(SLOTS < 2 ? 2 : SLOTS), .STALL_SEED(STALL_SEED)) u_fifo0 (
    .clk(clk), .rst(rst), .s_data(f0_in), .s_valid(f0_in_valid), .s_ready(f0_ready),
    .m_data(f0_out), .m_valid(f0_valid), .m_ready(f0_pop), .count(f0_count));
tni_fifo #(.WIDTH(RES_CORE + SW), .DEPTH(SLOTS < 2 ? 2 : SLOTS),
           .STALL_SEED(STALL_SEED == 0 ? 0 : STALL_SEED + 1)) u_fifo1 (
    .clk(clk), .rst(rst), .s_data(s_res), .s_valid(s_res_valid), .s_ready(s_res_ready),
    .m_data(f1_out), .m_valid(f1_valid), .m_ready(f1_pop), .count(f1_count));

// ---------------------------------------------------------------- stage A
wire [SW-1:0] a1_slot  = f1_out[RES_CORE +: SW];
wire          a1_found = f1_out[XB_FOUND];
wire [31:0]   a1_prim  = f1_out[XB_PRIM +: 32];
wire [W-1:0]  a1_t     = f1_out[XB_T +: W];
wire [W-1:0]  a1_u     = f1_out[XB_U +: W];
wire [W-1:0]  a1_v     = f1_out[XB_V +: W];
wire          a1_shd   = (a1_found && rb_any[a1_slot]) || rb_cshd[a1_slot];

wire hit_q_ready;
wire d_hit_req;                         // D sends a finished ray this cycle
wire a1_wants_pipe = f1_valid && !a1_shd;
wire a1_shd_go     = f1_valid && a1_shd && !d_hit_req && hit_q_ready;
// priorities as in tni_trv2: IST results, then new rays while a slot is free,
// then FIFO#0
wire sel_r1  = a1_wants_pipe;
wire sel_new = !sel_r1 && s_ray_valid && have_free;
wire sel_r0  = !sel_r1 && !sel_new && f0_valid;

assign s_ray_ready    = !a1_wants_pipe && have_free && node_req_ready;
assign node_req_valid = sel_r1 || sel_r0 || sel_new;
assign f1_pop         = (sel_r1 && node_req_ready) || a1_shd_go;
assign f0_pop         = sel_r0 && node_req_ready;
wire   new_fire       = sel_new && node_req_ready;

wire [TOK_W-1:0] tok_r1  = {a1_slot, rb_cnode[a1_slot], rb_cst[a1_slot], rb_cmode[a1_slot],
                            rb_ccur[a1_slot]};
wire [TOK_W-1:0] tok_new = {free_slot, 32'd0, ST_TRV, 1'b0, TNI_NULL};
wire [TOK_W-1:0] tok_a   = sel_r1 ? tok_r1 : sel_r0 ? f0_out : tok_new;
wire [SW-1:0]    a_slot  = tok_a[TOK_W-1 -: SW];
wire [31:0]      a_node  = tok_a[TOK_W-SW-1 -: 32];
wire [1:0]       a_st    = tok_a[33 +: 2];
wire             a_bt    = tok_a[32];

// what the pass fetches: TRV and a backtrack POST their node, LCHD and RCHD a child
wire [31:0] a_child = rb_child[a_slot];
wire [31:0] a_fetch = a_st == ST_LCHD ? a_child : a_st == ST_RCHD ? a_child + 32'd1 : a_node;

assign node_req_user   = tok_a;
assign node_req_bypass = a_st == ST_POST && !a_bt;
assign node_req_addr   = cfg_classic_base + (a_fetch << $clog2(TNI_CLASSIC_NODE_WORDS * 4));

// IST step trace (the single-pipeline IST step carries no BT bit)
wire [16:0] a1_cnt = rb_jcount[a1_slot];
wire [7:0]  a1_act = (a1_shd ? A_SHD : 8'd0) | (a1_found ? A_HIT : 8'd0);
assign tr_ist_valid = f1_pop;
assign tr_ist = {8'd0, a1_shd ? TNI_NULL : rb_cnode[a1_slot], a1_act,
                 (a1_cnt > 17'd127) ? 8'd127 : a1_cnt[7:0], rb_jfirst[a1_slot], K_IST,
                 rb_id[a1_slot]};

// ------------------------------------------------ stage C: ray-AABB
function [W-1:0] cn_f;   // float field of word i of a classic node
    input [255:0] d;
    input integer i;
    cn_f = d[32 * i +: W];
endfunction

wire [SW-1:0] c_slot = node_rsp_user[TOK_W-1 -: SW];
wire [3*W-1:0] c_bmin = {cn_f(node_rsp_data, TNI_CLASSIC_NODE_BOX_MIN_Z_W),
                         cn_f(node_rsp_data, TNI_CLASSIC_NODE_BOX_MIN_Y_W),
                         cn_f(node_rsp_data, TNI_CLASSIC_NODE_BOX_MIN_X_W)};
wire [3*W-1:0] c_bmax = {cn_f(node_rsp_data, TNI_CLASSIC_NODE_BOX_MAX_Z_W),
                         cn_f(node_rsp_data, TNI_CLASSIC_NODE_BOX_MAX_Y_W),
                         cn_f(node_rsp_data, TNI_CLASSIC_NODE_BOX_MAX_X_W)};
wire [31:0] c_child = node_rsp_data[32 * TNI_CLASSIC_NODE_CHILD_W +: 32];
wire [7:0]  c_count = node_rsp_data[32 * TNI_CLASSIC_NODE_COUNT_W + TNI_CLASSIC_NODE_COUNT_LSB +: 8];
wire [23:0] c_par24 = node_rsp_data[32 * TNI_CLASSIC_NODE_PARENT_W + TNI_CLASSIC_NODE_PARENT_LSB +: 24];
wire [31:0] c_par   = &c_par24 ? TNI_NULL : {8'd0, c_par24};

wire             d_valid, d_h_raw;
wire [W-1:0]     d_e;
wire [TOK_W+META_W-1:0] d_user;
wire             d_ready;

tni_ray_aabb1 #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS),
                .STAGES(BOX_STAGES), .USER_W(TOK_W + META_W)) u_box (
    .clk(clk), .rst(rst),
    .s_org(rb_org[c_slot]), .s_inv(rb_inv[c_slot]), .s_tmin(rb_tmin[c_slot]), .s_tmax(rb_tmax[c_slot]),
    .s_bmin(c_bmin), .s_bmax(c_bmax),
    .s_user({node_rsp_user, c_child, c_count, c_par}),
    .s_valid(node_rsp_valid), .s_ready(node_rsp_ready),
    .m_hit(d_h_raw), .m_entry(d_e), .m_user(d_user),
    .m_valid(d_valid), .m_ready(d_ready));

// ------------------------------------------------ stage D: next state
wire [SW-1:0] d_slot  = d_user[TOK_W+META_W-1 -: SW];
wire [31:0]   d_node  = d_user[TOK_W+META_W-SW-1 -: 32];
wire [1:0]    d_st    = d_user[META_W + 33 +: 2];
wire          d_bt    = d_user[META_W + 32];
wire [31:0]   d_cur   = d_user[META_W +: 32];
wire [31:0]   d_child = d_user[40 +: 32];    // of the fetched record
wire [7:0]    d_count = d_user[32 +: 8];
wire [31:0]   d_par   = d_user[0 +: 32];
// a POST pass's box result is not looked at (in a bypass it is undefined)
wire          d_h     = d_h_raw && rb_ok[d_slot] && d_st != ST_POST;
wire [W-1:0]  d_tmax  = rb_tmax[d_slot];
wire [32*D-1:0] d_sn  = rb_sn[d_slot];
wire [W*D-1:0]  d_se  = rb_se[d_slot];
wire [PW-1:0]   d_sp  = rb_sp[d_slot];
wire            d_ovf = rb_ovf[d_slot];
wire            d_first = rb_first[d_slot];
// POST: the node's children and the LCHD / RCHD results
wire [31:0]   p_lc   = rb_child[d_slot];
wire [31:0]   p_rc   = p_lc + 32'd1;
wire          p_hl   = rb_hl[d_slot];
wire          p_hr   = rb_hr[d_slot];
wire [31:0]   p_par  = rb_par[d_slot];

wire near_l;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_order (
    .a(rb_tl[d_slot]), .b(rb_tr[d_slot]), .le(near_l), .lt(unused_lt));

reg [31:0]     n_node, n_cur, pop_par, tr_next;
reg [1:0]      n_st;
reg            n_mode, go_ist, do_pop, push, shd, drop, pop_found, set_child;
reg [31:0]     set_child_v;
reg [7:0]      act, npop, tr_hits;
reg [31:0]     near, far;
reg [W-1:0]    far_e;
reg            miss_root;

// the short stack, the same rule as tni_trv2's
wire            st_found, st_full;
wire [31:0]     st_node;
wire [7:0]      st_npop;
wire [32*D-1:0] n_sn;
wire [W*D-1:0]  n_se;
wire [PW-1:0]   n_sp;
wire            n_ovf;
tni_stack_next #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DEPTH(D)) u_stack (
    .sn(d_sn), .se(d_se), .sp(d_sp), .ovf(d_ovf), .tmax(d_tmax),
    .push(push), .push_node(far), .push_entry(far_e), .pop(do_pop),
    .found(st_found), .node(st_node), .npop(st_npop), .full(st_full),
    .n_sn(n_sn), .n_se(n_se), .n_sp(n_sp), .n_ovf(n_ovf));

always @* begin
    near     = near_l ? p_lc : p_rc;
    far      = near_l ? p_rc : p_lc;
    far_e    = near_l ? rb_tr[d_slot] : rb_tl[d_slot];
    miss_root = 1'b0;
    n_node   = d_node;
    n_st     = ST_TRV;
    n_mode   = 1'b0;
    n_cur    = TNI_NULL;
    go_ist   = 1'b0;
    do_pop   = 1'b0;
    pop_par  = d_par;
    push     = 1'b0;
    shd      = 1'b0;
    drop     = 1'b0;
    pop_found = 1'b0;
    set_child = 1'b0;
    set_child_v = d_child;
    act      = 8'd0;
    npop     = 8'd0;
    tr_hits  = 8'd0;
    tr_next  = TNI_NULL;
    case (d_st)
    ST_TRV: begin
        if (d_first) begin
            tr_hits   = {7'd0, d_h};
            miss_root = !d_h;
        end
        if (miss_root) begin
            shd = 1'b1;
            act = A_SHD;
        end else if (d_count != 8'd0) begin
            go_ist  = 1'b1;
            do_pop  = 1'b1;
            pop_par = d_par;
        end else begin
            n_st      = ST_LCHD;
            tr_next   = d_node;
            set_child = 1'b1;
        end
    end
    ST_LCHD, ST_RCHD: begin
        n_st    = d_st == ST_LCHD ? ST_RCHD : ST_POST;
        n_mode  = d_bt;
        n_cur   = d_cur;
        tr_hits = {7'd0, d_h};
        act     = d_bt ? A_BT : 8'd0;
        tr_next = d_st == ST_LCHD ? p_lc : p_rc;
    end
    default: begin   // ST_POST
        tr_hits = {6'd0, p_hr, p_hl};
        if (!d_bt) begin
            if (p_hl && p_hr) begin
                n_node = near;
                push   = 1'b1;
            end else if (p_hl) begin
                n_node = p_lc;
            end else if (p_hr) begin
                n_node = p_rc;
            end else begin
                do_pop  = 1'b1;
                pop_par = p_par;
            end
            tr_next = n_node;
        end else if (near == d_cur && (near_l ? p_hr : p_hl)) begin
            // backtrack down to the far child
            n_node  = far;
            tr_next = far;
        end else if (d_par == TNI_NULL) begin
            shd = 1'b1;
            act = A_SHD;
        end else begin
            // climb: a backtrack pass at the parent, coming from this node
            n_node      = d_par;
            n_st        = ST_LCHD;
            n_mode      = 1'b1;
            n_cur       = d_node;
            act         = A_BT;
            tr_next     = d_par;
            set_child   = 1'b1;
            set_child_v = (d_node - 32'd1) | 32'd1;
        end
    end
    endcase
    if (push) begin
        act  = act | A_PUSH;
        drop = st_full;
        if (st_full) act = act | A_DROP;
    end
    if (do_pop) begin
        act       = act | A_POP;
        pop_found = st_found;
        npop      = st_npop;
        if (st_found) begin
            n_node  = st_node;
            tr_next = st_node;
        end else if (d_ovf && pop_par != TNI_NULL) begin
            n_node      = pop_par;
            n_st        = ST_LCHD;
            n_mode      = 1'b1;
            n_cur       = d_node;
            act         = act | A_BT;
            tr_next     = pop_par;
            set_child   = 1'b1;
            set_child_v = (d_node - 32'd1) | 32'd1;
        end else begin
            shd     = 1'b1;
            act     = act | A_SHD;
            tr_next = TNI_NULL;
        end
    end
    if (go_ist) act = act | A_IST;
end

wire d_to_hit = shd && !go_ist;
assign d_hit_req  = d_valid && d_to_hit;
assign d_ready    = go_ist ? job_q_ready : d_to_hit ? hit_q_ready : f0_ready;
wire   d_fire     = d_valid && d_ready;

assign f0_in       = {d_slot, n_node, n_st, n_mode, n_cur};
assign f0_in_valid = d_valid && !go_ist && !d_to_hit;

// jobs wait in a FIFO of SLOTS entries, as in tni_trv2
wire job_q_ready;
/* verilator lint_off UNUSEDSIGNAL */
wire [SW:0] job_q_count;
/* verilator lint_on UNUSEDSIGNAL */
tni_fifo #(.WIDTH(JOB_CORE + SW), .DEPTH(SLOTS < 2 ? 2 : SLOTS)) u_jobq (
    .clk(clk), .rst(rst),
    .s_data({d_slot, {9'd0, d_count}, d_child, rb_any[d_slot], rb_hit[d_slot], d_tmax,
             rb_tmin[d_slot], rb_shear[d_slot], rb_k[d_slot], rb_dir[d_slot], rb_org[d_slot]}),
    .s_valid(d_valid && go_ist), .s_ready(job_q_ready),
    .m_data(m_job), .m_valid(m_job_valid), .m_ready(m_job_ready), .count(job_q_count));

wire [2:0] d_kind = d_st == ST_TRV ? K_TRV : d_st == ST_LCHD ? K_LCHD
                  : d_st == ST_RCHD ? K_RCHD : K_POST;
assign tr_pass_valid = d_fire;
assign tr_pass = {npop, tr_next, act, tr_hits, d_node, d_kind, rb_id[d_slot]};

// ------------------------------------------------------------ hit output
wire [HIT_BITS-1:0] hit_d = {rb_v[d_slot], rb_u[d_slot], rb_t[d_slot], rb_prim[d_slot],
                             rb_hit[d_slot], rb_id[d_slot]};
wire [HIT_BITS-1:0] hit_a = a1_found ? {a1_v, a1_u, a1_t, a1_prim, 1'b1, rb_id[a1_slot]}
                                     : {rb_v[a1_slot], rb_u[a1_slot], rb_t[a1_slot],
                                        rb_prim[a1_slot], rb_hit[a1_slot], rb_id[a1_slot]};
/* verilator lint_off UNUSEDSIGNAL */
wire [2:0] hit_q_count;
/* verilator lint_on UNUSEDSIGNAL */
tni_fifo #(.WIDTH(HIT_BITS), .DEPTH(4)) u_hitq (
    .clk(clk), .rst(rst),
    .s_data(d_hit_req ? hit_d : hit_a), .s_valid((d_hit_req && d_fire) || a1_shd_go),
    .s_ready(hit_q_ready),
    .m_data(m_hit), .m_valid(m_hit_valid), .m_ready(m_hit_ready), .count(hit_q_count));

// ------------------------------------------------------------ state update
reg [31:0] c_trv, c_lchd, c_rchd, c_post, c_bt, c_push, c_pop, c_drop, c_jobs, c_done, c_ovf;
assign counters = {c_post, c_rchd, c_lchd, c_ovf, c_done, c_jobs, c_drop, c_pop, c_push, c_bt,
                   c_trv};

wire d_free = d_fire && d_to_hit;
wire a_free = a1_shd_go;

always @(posedge clk) begin
    if (new_fire) begin
        rb_id[free_slot]    <= s_ray[RB_ID +: 32];
        rb_any[free_slot]   <= s_ray[RB_ANY];
        rb_ok[free_slot]    <= new_ok;
        rb_k[free_slot]     <= s_ray[RB_K +: 6];
        rb_org[free_slot]   <= s_ray[RB_ORG +: 3*W];
        rb_dir[free_slot]   <= s_ray[RB_DIR +: 3*W];
        rb_inv[free_slot]   <= s_ray[RB_INV +: 3*W];
        rb_shear[free_slot] <= s_ray[RB_SHEAR +: 3*W];
        rb_tmin[free_slot]  <= s_ray[RB_TMIN +: W];
        rb_tmax[free_slot]  <= s_ray[RB_TMAX +: W];
        rb_hit[free_slot]   <= 1'b0;
        rb_prim[free_slot]  <= TNI_NULL;
        rb_t[free_slot]     <= F_INF;
        rb_u[free_slot]     <= {W{1'b0}};
        rb_v[free_slot]     <= {W{1'b0}};
        rb_sp[free_slot]    <= {PW{1'b0}};
        rb_ovf[free_slot]   <= 1'b0;
    end
    // a result back from the IST
    if (f1_pop && a1_found) begin
        rb_hit[a1_slot]  <= 1'b1;
        rb_prim[a1_slot] <= a1_prim;
        rb_t[a1_slot]    <= a1_t;
        rb_u[a1_slot]    <= a1_u;
        rb_v[a1_slot]    <= a1_v;
        if (!rb_any[a1_slot])
            rb_tmax[a1_slot] <= a1_t;
    end
    // rb_first: set by a new ray, cleared by its first TRV pass (never both at once:
    // the slot of a new ray has no token in D)
    if (new_fire)
        rb_first[free_slot] <= 1'b1;
    if (d_fire) begin
        if (d_st == ST_TRV) begin
            rb_first[d_slot] <= 1'b0;
            rb_par[d_slot]   <= d_par;
        end
        if (d_st == ST_LCHD) begin
            rb_hl[d_slot] <= d_h;
            rb_tl[d_slot] <= d_e;
        end
        if (d_st == ST_RCHD) begin
            rb_hr[d_slot] <= d_h;
            rb_tr[d_slot] <= d_e;
        end
        if (set_child)
            rb_child[d_slot] <= set_child_v;
        rb_sn[d_slot]  <= n_sn;
        rb_se[d_slot]  <= n_se;
        rb_sp[d_slot]  <= n_sp;
        rb_ovf[d_slot] <= n_ovf;
        if (go_ist) begin
            rb_cnode[d_slot]  <= n_node;
            rb_cst[d_slot]    <= n_st;
            rb_cmode[d_slot]  <= n_mode;
            rb_ccur[d_slot]   <= n_cur;
            rb_cshd[d_slot]   <= shd;
            rb_jfirst[d_slot] <= d_child;
            rb_jcount[d_slot] <= {9'd0, d_count};
        end
    end
    // slots: taken by a new ray, given back when a ray leaves
    if (new_fire) busy[free_slot] <= 1'b1;
    if (d_free)   busy[d_slot]    <= 1'b0;
    if (a_free)   busy[a1_slot]   <= 1'b0;
    // counters
    if (d_fire) begin
        c_trv  <= c_trv  + {31'd0, d_st == ST_TRV};
        c_lchd <= c_lchd + {31'd0, d_st == ST_LCHD};
        c_rchd <= c_rchd + {31'd0, d_st == ST_RCHD};
        c_post <= c_post + {31'd0, d_st == ST_POST};
        c_bt   <= c_bt   + {31'd0, d_st == ST_POST && d_bt};
        c_push <= c_push + {31'd0, push};
        c_pop  <= c_pop  + {31'd0, do_pop && pop_found};
        c_drop <= c_drop + {31'd0, drop};
        c_jobs <= c_jobs + {31'd0, go_ist};
    end
    c_done <= c_done + {31'd0, d_free} + {31'd0, a_free};
    c_ovf  <= c_ovf + {31'd0, d_free && n_ovf} + {31'd0, a_free && rb_ovf[a1_slot]};
    if (rst) begin
        busy   <= {SLOTS{1'b0}};
        c_trv  <= 32'd0;
        c_lchd <= 32'd0;
        c_rchd <= 32'd0;
        c_post <= 32'd0;
        c_bt   <= 32'd0;
        c_push <= 32'd0;
        c_pop  <= 32'd0;
        c_drop <= 32'd0;
        c_jobs <= 32'd0;
        c_done <= 32'd0;
        c_ovf  <= 32'd0;
    end
end

endmodule

`resetall
