// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Two-AABB traversal unit (TRV), the paper's proposal; rules in
// docs/traversal.md, step for step the same as model/traverse.py two_aabb().
//
//   FIFO#2 (s_ray) ──┐
//   FIFO#1 (s_res) ──┼─► A: arbiter ─► node L1 ─► C: dual ray-AABB ─► D: next state ─┬─► FIFO#0
//   FIFO#0 ──────────┘   (ray buffer)                                                 ├─► m_job (IST)
//                                                                                     └─► m_hit (SHD)
//
// Every ray in flight owns one slot of the ray buffer (origin, 1/d, bounds, hit
// record, short stack, continuation after an IST job) and exactly one token
// that circulates: A, the node L1, the ray-AABB pipeline, D, and FIFO#0, or the
// IST and FIFO#1.  FIFO#0 and FIFO#1 hold SLOTS tokens each, so D and the IST
// can always hand on a token and the loop cannot deadlock.
//
// A: in priority order a result back from the IST (update tmax and the hit,
//    then continue or finish), a new ray into a free slot, a token from FIFO#0.
// D: the decision of DESIGN section 4 at the bottom of the pipeline, with the
//    pop (skipping entries beyond tmax) in the same pass, drop-oldest pushes and
//    parent-pointer backtracking.
module tni_trv2 #(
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
    input  wire [31:0]                 cfg_two_base,   // byte address of the two-BVH region
    // new rays (FIFO#2 side)
    input  wire [RAY_BITS-1:0]         s_ray,
    input  wire                        s_ray_valid,
    output wire                        s_ray_ready,
    // node fetch through the L1 (the token rides along as user bits)
    output wire [31:0]                 node_req_addr,
    output wire [TOK_W-1:0]            node_req_user,
    output wire                        node_req_valid,
    input  wire                        node_req_ready,
    input  wire [511:0]                node_rsp_data,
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
    // counters (tni_bus.vh C_*; the LCHD/RCHD/POST ones are 0 here)
    output wire [C_TRV_N*32-1:0]       counters
);

localparam W   = EXP_W + MAN_W + 1;
localparam SW  = SLOTS > 1 ? $clog2(SLOTS) : 1;
localparam D   = STACK_DEPTH;
localparam PW  = $clog2(D + 1);          // stack pointer bits (0..D)
localparam TOK_W  = SW + 32 + 1 + 32;    // {slot, node, backtrack, cur}
localparam META_W = 32 * 3 + 16 * 2;     // {lchild, rchild, parent, lnum, rnum}

`include "tni_layout.vh"
`include "tni_bus.vh"

localparam [W-1:0] F_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};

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
reg [31:0]    rb_cnode [0:SLOTS-1];   // continuation after the IST job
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
// A new ray goes before FIFO#0 while a slot is free: the buffer then stays full
// and the rays in flight hide the memory and IST latency.  FIFO#0 is never
// starved for long: every new ray takes a slot.
wire sel_r1  = a1_wants_pipe;
wire sel_new = !sel_r1 && s_ray_valid && have_free;
wire sel_r0  = !sel_r1 && !sel_new && f0_valid;

assign s_ray_ready    = !a1_wants_pipe && have_free && node_req_ready;
assign node_req_valid = sel_r1 || sel_r0 || sel_new;
assign f1_pop         = (sel_r1 && node_req_ready) || a1_shd_go;
assign f0_pop         = sel_r0 && node_req_ready;
wire   new_fire       = sel_new && node_req_ready;

wire [TOK_W-1:0] tok_r1  = {a1_slot, rb_cnode[a1_slot], rb_cmode[a1_slot], rb_ccur[a1_slot]};
wire [TOK_W-1:0] tok_new = {free_slot, 32'd0, 1'b0, TNI_NULL};
wire [TOK_W-1:0] tok_a   = sel_r1 ? tok_r1 : sel_r0 ? f0_out : tok_new;
wire [31:0]      a_node  = tok_a[TOK_W-SW-1 -: 32];

assign node_req_user = tok_a;
assign node_req_addr = cfg_two_base + (a_node << $clog2(TNI_TWO_NODE_WORDS * 4));

// IST step trace
wire [16:0] a1_cnt = rb_jcount[a1_slot];
wire [7:0]  a1_act = (a1_shd ? A_SHD : 8'd0) | (a1_found ? A_HIT : 8'd0)
                   | ((rb_cmode[a1_slot] && !a1_shd) ? A_BT : 8'd0);
assign tr_ist_valid = f1_pop;
assign tr_ist = {8'd0, a1_shd ? TNI_NULL : rb_cnode[a1_slot], a1_act,
                 (a1_cnt > 17'd127) ? 8'd127 : a1_cnt[7:0], rb_jfirst[a1_slot], K_IST,
                 rb_id[a1_slot]};

// ------------------------------------------------ stage C: dual ray-AABB
wire [SW-1:0] c_slot = node_rsp_user[TOK_W-1 -: SW];
wire [3*W-1:0] c_lmin = {rec_f(node_rsp_data, TNI_TWO_NODE_LC_MIN_Z_W), rec_f(node_rsp_data, TNI_TWO_NODE_LC_MIN_Y_W), rec_f(node_rsp_data, TNI_TWO_NODE_LC_MIN_X_W)};
wire [3*W-1:0] c_lmax = {rec_f(node_rsp_data, TNI_TWO_NODE_LC_MAX_Z_W), rec_f(node_rsp_data, TNI_TWO_NODE_LC_MAX_Y_W), rec_f(node_rsp_data, TNI_TWO_NODE_LC_MAX_X_W)};
wire [3*W-1:0] c_rmin = {rec_f(node_rsp_data, TNI_TWO_NODE_RC_MIN_Z_W), rec_f(node_rsp_data, TNI_TWO_NODE_RC_MIN_Y_W), rec_f(node_rsp_data, TNI_TWO_NODE_RC_MIN_X_W)};
wire [3*W-1:0] c_rmax = {rec_f(node_rsp_data, TNI_TWO_NODE_RC_MAX_Z_W), rec_f(node_rsp_data, TNI_TWO_NODE_RC_MAX_Y_W), rec_f(node_rsp_data, TNI_TWO_NODE_RC_MAX_X_W)};
wire [31:0] c_lch  = node_rsp_data[32 * TNI_TWO_NODE_LCHILD_W +: 32];
wire [31:0] c_rch  = node_rsp_data[32 * TNI_TWO_NODE_RCHILD_W +: 32];
wire [31:0] c_par  = node_rsp_data[32 * TNI_TWO_NODE_PARENT_W +: 32];
wire [15:0] c_lnum = node_rsp_data[32 * TNI_TWO_NODE_LPRIMS_NUM_W + TNI_TWO_NODE_LPRIMS_NUM_LSB +: 16];
wire [15:0] c_rnum = node_rsp_data[32 * TNI_TWO_NODE_RPRIMS_NUM_W + TNI_TWO_NODE_RPRIMS_NUM_LSB +: 16];

wire             d_valid, d_hl_raw, d_hr_raw;
wire [W-1:0]     d_tl, d_tr;
wire [TOK_W+META_W-1:0] d_user;
wire             d_ready;

tni_ray_aabb2 #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS),
                .STAGES(BOX_STAGES), .USER_W(TOK_W + META_W)) u_box (
    .clk(clk), .rst(rst),
    .s_org(rb_org[c_slot]), .s_inv(rb_inv[c_slot]), .s_tmin(rb_tmin[c_slot]), .s_tmax(rb_tmax[c_slot]),
    .s_lmin(c_lmin), .s_lmax(c_lmax), .s_rmin(c_rmin), .s_rmax(c_rmax),
    .s_user({node_rsp_user, c_lch, c_rch, c_par, c_lnum, c_rnum}),
    .s_valid(node_rsp_valid), .s_ready(node_rsp_ready),
    .m_hit_l(d_hl_raw), .m_hit_r(d_hr_raw), .m_entry_l(d_tl), .m_entry_r(d_tr), .m_user(d_user),
    .m_valid(d_valid), .m_ready(d_ready));

// ------------------------------------------------ stage D: next state
wire [SW-1:0] d_slot = d_user[TOK_W+META_W-1 -: SW];
wire [31:0]   d_node = d_user[TOK_W+META_W-SW-1 -: 32];
wire          d_bt   = d_user[META_W + 32];
wire [31:0]   d_cur  = d_user[META_W +: 32];
wire [31:0]   d_lch  = d_user[96 +: 32];
wire [31:0]   d_rch  = d_user[64 +: 32];
wire [31:0]   d_par  = d_user[32 +: 32];
wire [15:0]   d_lnum = d_user[16 +: 16];
wire [15:0]   d_rnum = d_user[0 +: 16];
wire          d_hl   = d_hl_raw && rb_ok[d_slot];
wire          d_hr   = d_hr_raw && rb_ok[d_slot];
wire [W-1:0]  d_tmax = rb_tmax[d_slot];
wire [32*D-1:0] d_sn = rb_sn[d_slot];
wire [W*D-1:0]  d_se = rb_se[d_slot];
wire [PW-1:0]   d_sp = rb_sp[d_slot];
wire            d_ovf = rb_ovf[d_slot];

wire left_first;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_order (.a(d_tl), .b(d_tr), .le(left_first), .lt(unused_lt));

reg [31:0]     n_node, n_cur, j_start;
reg [16:0]     j_count;
reg            n_mode, go_ist, do_pop, push, shd, drop, pop_found;
reg [7:0]      act, npop;
reg [31:0]     first, second;
reg [W-1:0]    second_e;
reg            lleaf, rleaf;

// the short stack: what a pop would find, and the stack after this pass
wire            st_found, st_full;
wire [31:0]     st_node;
wire [7:0]      st_npop;
wire [32*D-1:0] n_sn;
wire [W*D-1:0]  n_se;
wire [PW-1:0]   n_sp;
wire            n_ovf;
tni_stack_next #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DEPTH(D)) u_stack (
    .sn(d_sn), .se(d_se), .sp(d_sp), .ovf(d_ovf), .tmax(d_tmax),
    .push(push), .push_node(second), .push_entry(second_e), .pop(do_pop),
    .found(st_found), .node(st_node), .npop(st_npop), .full(st_full),
    .n_sn(n_sn), .n_se(n_se), .n_sp(n_sp), .n_ovf(n_ovf));

always @* begin
    lleaf    = d_lnum != 16'd0;
    rleaf    = d_rnum != 16'd0;
    first    = left_first ? d_lch : d_rch;
    second   = left_first ? d_rch : d_lch;
    second_e = left_first ? d_tr : d_tl;
    n_node   = TNI_NULL;
    n_mode   = 1'b0;
    n_cur    = TNI_NULL;
    go_ist   = 1'b0;
    do_pop   = 1'b0;
    push     = 1'b0;
    shd      = 1'b0;
    drop     = 1'b0;
    pop_found = 1'b0;
    j_start  = d_lch;
    j_count  = {1'b0, d_lnum};
    act      = 8'd0;
    npop     = 8'd0;
    if (!d_bt) begin
        if (d_hl && !d_hr) begin
            if (!lleaf) n_node = d_lch;
            else begin go_ist = 1'b1; j_start = d_lch; j_count = {1'b0, d_lnum}; do_pop = 1'b1; end
        end
        if (d_hr && !d_hl) begin
            if (!rleaf) n_node = d_rch;
            else begin go_ist = 1'b1; j_start = d_rch; j_count = {1'b0, d_rnum}; do_pop = 1'b1; end
        end
        if (!d_hl && !d_hr) do_pop = 1'b1;
        if (d_hl && d_hr) begin
            if (!lleaf && !rleaf) begin
                n_node = first;
                push   = 1'b1;
            end else if (lleaf && !rleaf) begin
                go_ist = 1'b1; j_start = d_lch; j_count = {1'b0, d_lnum}; n_node = d_rch;
            end else if (rleaf && !lleaf) begin
                go_ist = 1'b1; j_start = d_rch; j_count = {1'b0, d_rnum}; n_node = d_lch;
            end else begin
                go_ist = 1'b1; do_pop = 1'b1; j_start = d_lch;
                j_count = {1'b0, d_lnum} + {1'b0, d_rnum};
            end
        end
    end else begin
        // backtrack pass at this node, coming up from d_cur
        if (!lleaf && !rleaf && first == d_cur && (left_first ? d_hr : d_hl)) begin
            n_node = second;
        end else if (d_par == TNI_NULL) begin
            shd = 1'b1;
            act = act | A_SHD;
        end else begin
            n_node = d_par;
            n_mode = 1'b1;
            n_cur  = d_node;
            act    = act | A_BT;
        end
    end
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
            n_node = st_node;
        end else if (d_ovf && d_par != TNI_NULL) begin
            n_node = d_par;
            n_mode = 1'b1;
            n_cur  = d_node;
            act    = act | A_BT;
        end else begin
            shd = 1'b1;
            act = act | A_SHD;
        end
    end
    if (go_ist) act = act | A_IST;
end

wire d_to_hit = shd && !go_ist;
assign d_hit_req  = d_valid && d_to_hit;
assign d_ready    = go_ist ? job_q_ready : d_to_hit ? hit_q_ready : f0_ready;
wire   d_fire     = d_valid && d_ready;

assign f0_in       = {d_slot, n_node, n_mode, n_cur};
assign f0_in_valid = d_valid && !go_ist && !d_to_hit;

// jobs wait in a FIFO of SLOTS entries: D never stalls on a busy IST, so rays
// that do not need it keep traversing
wire job_q_ready;
/* verilator lint_off UNUSEDSIGNAL */
wire [SW:0] job_q_count;
/* verilator lint_on UNUSEDSIGNAL */
tni_fifo #(.WIDTH(JOB_CORE + SW), .DEPTH(SLOTS < 2 ? 2 : SLOTS)) u_jobq (
    .clk(clk), .rst(rst),
    .s_data({d_slot, j_count, j_start, rb_any[d_slot], rb_hit[d_slot], d_tmax, rb_tmin[d_slot],
             rb_shear[d_slot], rb_k[d_slot], rb_dir[d_slot], rb_org[d_slot]}),
    .s_valid(d_valid && go_ist), .s_ready(job_q_ready),
    .m_data(m_job), .m_valid(m_job_valid), .m_ready(m_job_ready), .count(job_q_count));

assign tr_pass_valid = d_fire;
assign tr_pass = {npop, n_node, act, 6'd0, d_hr, d_hl, d_node, d_bt ? K_BT : K_TRV, rb_id[d_slot]};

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
reg [31:0] c_passes, c_bt, c_push, c_pop, c_drop, c_jobs, c_done, c_ovf;
assign counters = {96'd0, c_ovf, c_done, c_jobs, c_drop, c_pop, c_push, c_bt, c_passes};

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
    if (d_fire) begin
        rb_sn[d_slot]  <= n_sn;
        rb_se[d_slot]  <= n_se;
        rb_sp[d_slot]  <= n_sp;
        rb_ovf[d_slot] <= n_ovf;
        if (go_ist) begin
            rb_cnode[d_slot]  <= n_node;
            rb_cmode[d_slot]  <= n_mode;
            rb_ccur[d_slot]   <= n_cur;
            rb_cshd[d_slot]   <= shd;
            rb_jfirst[d_slot] <= j_start;
            rb_jcount[d_slot] <= j_count;
        end
    end
    // slots: taken by a new ray, given back when a ray leaves
    if (new_fire) busy[free_slot] <= 1'b1;
    if (d_free)   busy[d_slot]    <= 1'b0;
    if (a_free)   busy[a1_slot]   <= 1'b0;
    // counters
    if (d_fire) begin
        c_passes <= c_passes + 1'b1;
        c_bt     <= c_bt + {31'd0, d_bt};
        c_push   <= c_push + {31'd0, push};
        c_pop    <= c_pop + {31'd0, do_pop && pop_found};
        c_drop   <= c_drop + {31'd0, drop};
        c_jobs   <= c_jobs + {31'd0, go_ist};
    end
    c_done <= c_done + {31'd0, d_free} + {31'd0, a_free};
    c_ovf  <= c_ovf + {31'd0, d_free && n_ovf} + {31'd0, a_free && rb_ovf[a1_slot]};
    if (rst) begin
        busy     <= {SLOTS{1'b0}};
        c_passes <= 32'd0;
        c_bt     <= 32'd0;
        c_push   <= 32'd0;
        c_pop    <= 32'd0;
        c_drop   <= 32'd0;
        c_jobs   <= 32'd0;
        c_done   <= 32'd0;
        c_ovf    <= 32'd0;
    end
end

endmodule

`resetall
