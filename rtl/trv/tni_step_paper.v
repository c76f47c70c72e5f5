// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Step module of the paper-style single-pipeline TRV (ARCH_PAPER), inside
// tni_trv: the baseline as the paper draws it (its Figure 2 and section 3.1),
// beside the lean one (tni_step_single).  The states and passes are the
// single pipeline's (TRV, LCHD, RCHD, POST; tni_step1_decide), but:
//
//   * the computation is four sub-pipelines in sequence with a small buffer
//     (two entries, tni_skid: registered outputs, so that the next
//     sub-pipeline starts from flip-flops) between each and the next:
//       1  node fetch        the fetch address from the token (here), the
//                            core's request slice, node L1 and response slice
//       2  next state by     the record decoded (its primitive count is the
//          leaf test         leaf test), the order of the two child entries;
//                            one register stage
//       3  ray-AABB test     one tni_ray_aabb1 (BOX_STAGES)
//       4  next node with    the decision (tni_step1_decide) and the core's
//          the stack         pop and stage E
//   * a ray's per-state data (the node's left child and parent, the LCHD and
//     RCHD hits and entries) rides with its token (SP bus) through FIFO#0,
//     the IST's continuation and every sub-pipeline, instead of waiting in
//     per-slot registers: the "temporal data for state transition" the
//     paper's section 4.1 says the two-AABB pipeline removes;
//   * a leaf's pop is not done at the bottom of its TRV pass: after the IST
//     job the ray makes a POST pass at the leaf that finds no child hit and
//     pops (section 4.2: "the ray should pass three front sub-pipelines with
//     no operation"), with the tmax the job left.
//
// docs/rtl.md says where this reading of the paper is ours.  model/traverse.py
// paper_pipeline() is its golden model, step for step.
module tni_step_paper #(
`include "tni_step_params.vh"
) (
`include "tni_step_ports.vh"
);

`define TNI_STEP_ARCH ARCH_PAPER
`include "tni_step_head.vh"

localparam U_W = TOK_BITS + MP_BITS;   // what rides through the ray-AABB sub-pipeline

// the IST step carries no backtrack bit (its continuation is a POST or a pop's)
/* verilator lint_off UNUSEDSIGNAL */
wire unused_in = &{1'b0, r_state};
/* verilator lint_on UNUSEDSIGNAL */
assign r_bt = 1'b0;

// the token state: the pass, the backtrack bit and the per-state data
function [ST_W-1:0] state;
    input [1:0]   st;
    input         bt;
    input [31:0]  lc, par;
    input         hl, hr;
    input [W-1:0] tl, tr;
    begin
        state = {ST_W{1'b0}};
        state[SP_ST +: SP_ST_BITS]   = st;
        state[SP_BT +: SP_BT_BITS]   = bt;
        state[SP_LC +: SP_LC_BITS]   = lc;
        state[SP_PAR +: SP_PAR_BITS] = par;
        state[SP_HL]                 = hl;
        state[SP_HR]                 = hr;
        state[SP_TL +: W]            = tl;
        state[SP_TR +: W]            = tr;
    end
endfunction

// ------------------------------------------------------- per-slot state
reg rb_first [0:SLOTS-1];   // the next TRV pass is the ray's first (root box)

// --------------------------------------------- sub-pipeline 1: node fetch
// TRV and a backtrack POST fetch their node, LCHD and RCHD a child; a POST
// passes the L1 without a lookup
wire [31:0] a_node  = a_tok[TK_NODE +: TK_NODE_BITS];
wire [1:0]  a_st    = a_tok[TK_STATE + SP_ST +: SP_ST_BITS];
wire        a_bt    = a_tok[TK_STATE + SP_BT];
wire [31:0] a_lc    = a_tok[TK_STATE + SP_LC +: SP_LC_BITS];
wire [31:0] a_fetch = a_st == ST1_LCHD ? a_lc : a_st == ST1_RCHD ? a_lc + 32'd1 : a_node;
assign a_bypass = a_st == ST1_POST && !a_bt;
assign a_addr   = cfg_node_base + (a_fetch << $clog2(TNI_CLASSIC_NODE_WORDS * 4));

// ------------------------------ sub-pipeline 2: next state by leaf test
wire [3*W-1:0] c_bmin, c_bmax;
wire [31:0]    c_child, c_par;
wire [7:0]     c_count;
tni_classic_dec #(.W(W), .NODE_BITS(NODE_BITS)) u_dec (
    .rec(c_data), .bmin(c_bmin), .bmax(c_bmax), .child(c_child), .count(c_count), .par(c_par));
wire [SW-1:0] c_slot = c_tok[TK_SLOT +: TK_SLOT_BITS];
wire c_near_l;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_order (
    .a(c_tok[TK_STATE + SP_TL +: W]), .b(c_tok[TK_STATE + SP_TR +: W]), .le(c_near_l), .lt(unused_lt));
reg [U_W-1:0] c_user;
always @* begin
    c_user = {U_W{1'b0}};
    c_user[MP_BITS +: TOK_BITS]       = c_tok;
    c_user[MP_CHILD +: MP_CHILD_BITS] = c_child;
    c_user[MP_COUNT +: MP_COUNT_BITS] = c_count;
    c_user[MP_PAR +: MP_PAR_BITS]     = c_par;
    c_user[MP_NEARL]                  = c_near_l;
    c_user[MP_FIRST]                  = rb_first[c_slot];
end

// the register of sub-pipeline 2 and the buffer behind it: the box, the ray's
// box-test fields and what rides with the token
localparam B_W = 6 * W + 11 * W + U_W;
wire [B_W-1:0] s2_data, b2_data;
wire           s2_valid, s2_ready, b2_valid, b2_ready;
tni_stage #(.WIDTH(B_W)) u_sub2 (
    .clk(clk), .rst(rst),
    .s_data({c_bmin, c_bmax, c_org_min, c_org_max, c_inv, c_tmin, c_tmax, c_user}),
    .s_valid(c_valid), .s_ready(c_ready),
    .m_data(s2_data), .m_valid(s2_valid), .m_ready(s2_ready));
tni_skid #(.WIDTH(B_W)) u_buf2 (
    .clk(clk), .rst(rst), .s_data(s2_data), .s_valid(s2_valid), .s_ready(s2_ready),
    .m_data(b2_data), .m_valid(b2_valid), .m_ready(b2_ready));

// ------------------------------------------- sub-pipeline 3: ray-AABB test
wire [3*W-1:0] b_bmin, b_bmax, b_org_min, b_org_max, b_inv;
wire [W-1:0]   b_tmin, b_tmax;
wire [U_W-1:0] b_user;
assign {b_bmin, b_bmax, b_org_min, b_org_max, b_inv, b_tmin, b_tmax, b_user} = b2_data;
wire           x_hit;
wire [W-1:0]   x_entry;
wire [U_W-1:0] x_user;
wire           x_valid, x_ready;
tni_ray_aabb1 #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS),
                .STAGES(BOX_STAGES), .USER_W(U_W)) u_box (
    .clk(clk), .rst(rst),
    .s_org_min(b_org_min), .s_org_max(b_org_max), .s_inv(b_inv), .s_tmin(b_tmin), .s_tmax(b_tmax),
    .s_bmin(b_bmin), .s_bmax(b_bmax), .s_user(b_user), .s_valid(b2_valid), .s_ready(b2_ready),
    .m_hit(x_hit), .m_entry(x_entry), .m_user(x_user), .m_valid(x_valid), .m_ready(x_ready));
// the buffer in front of sub-pipeline 4
wire           h_raw;
wire [W-1:0]   e;
wire [U_W-1:0] d_user;
tni_skid #(.WIDTH(1 + W + U_W)) u_buf3 (
    .clk(clk), .rst(rst), .s_data({x_hit, x_entry, x_user}), .s_valid(x_valid), .s_ready(x_ready),
    .m_data({h_raw, e, d_user}), .m_valid(d_valid), .m_ready(d_ready));

// ----------------------- sub-pipeline 4: next node with the stack operation
assign d_tok = d_user[MP_BITS +: TOK_BITS];
wire [SW-1:0] slot  = d_tok[TK_SLOT +: TK_SLOT_BITS];
wire [31:0]   node  = d_tok[TK_NODE +: TK_NODE_BITS];
wire [31:0]   cur   = d_tok[TK_CUR +: TK_CUR_BITS];
wire [1:0]    st    = d_tok[TK_STATE + SP_ST +: SP_ST_BITS];
wire          bt    = d_tok[TK_STATE + SP_BT];
wire [31:0]   lc    = d_tok[TK_STATE + SP_LC +: SP_LC_BITS];
wire [31:0]   t_par = d_tok[TK_STATE + SP_PAR +: SP_PAR_BITS];
wire          hl    = d_tok[TK_STATE + SP_HL];
wire          hr    = d_tok[TK_STATE + SP_HR];
wire [W-1:0]  tl    = d_tok[TK_STATE + SP_TL +: W];
wire [W-1:0]  tr    = d_tok[TK_STATE + SP_TR +: W];
wire [31:0]   child = d_user[MP_CHILD +: MP_CHILD_BITS];   // of the fetched record
wire [7:0]    count = d_user[MP_COUNT +: MP_COUNT_BITS];
wire [31:0]   par   = d_user[MP_PAR +: MP_PAR_BITS];
wire          first = d_user[MP_FIRST];
// a POST pass's box result is not looked at (in a bypass it is undefined)
wire          h     = h_raw && d_ok && st != ST1_POST;

wire [1:0]  st_n;
/* verilator lint_off UNUSEDSIGNAL */   // N_CNT of its 32 bits
wire [31:0] cnt;
/* verilator lint_on UNUSEDSIGNAL */
wire        bt_n, set_lc;
wire [31:0] lc_n;
tni_step1_decide #(.W(W), .LEAF_POP(0)) u_decide (
    .st(st), .bt(bt), .first(first), .h(h), .count(count), .child(child), .par(par),
    .node(node), .cur(cur), .lc(lc), .hl(hl), .hr(hr), .tl(tl), .tr(tr),
    .near_l(d_user[MP_NEARL]), .post_par(t_par),
    .node_n(d_node_n), .st_n(st_n), .bt_n(bt_n), .cur_n(d_cur_n), .ist(d_ist), .shd(d_shd),
    .act(d_act), .push(d_push), .push_node(d_push_node), .push_entry(d_push_entry),
    .pop(d_pop), .pop_par(d_pop_par), .hits(d_hits), .next(d_next), .set_lc(set_lc), .lc_n(lc_n),
    .kind(d_kind), .cnt(cnt));

// the next pass's per-state data: a TRV pass keeps its node's left child and
// parent (a leaf's POST after the IST finds no child hit); LCHD adds its hit
// and entry, RCHD its own; a climb keeps our left sibling; a TRV pass next
// (never a backtrack pass) is a first visit and starts from zeros, like the core's
wire [31:0]  par_n = st == ST1_TRV ? par : t_par;
wire         hl_n  = st == ST1_LCHD ? h : st == ST1_TRV ? 1'b0 : hl;
wire         hr_n  = st == ST1_RCHD ? h : st == ST1_TRV ? 1'b0 : hr;
wire [W-1:0] tl_n  = st == ST1_LCHD ? e : st == ST1_TRV ? {W{1'b0}} : tl;
wire [W-1:0] tr_n  = st == ST1_RCHD ? e : st == ST1_TRV ? {W{1'b0}} : tr;
wire [31:0]  lc_k  = set_lc ? lc_n : st == ST1_TRV ? 32'd0 : lc;
assign d_state_n  = st_n == ST1_TRV ? {ST_W{1'b0}} : state(st_n, bt_n, lc_k, par_n, hl_n, hr_n, tl_n, tr_n);
assign d_bt_state = state(ST1_LCHD, 1'b1, lc_n, 32'd0, 1'b0, 1'b0, {W{1'b0}}, {W{1'b0}});
assign d_jfirst   = child;
assign d_jcount   = {9'd0, count};
assign d_cnt = cnt[N_CNT-1:0];

// ------------------------------------------------------- per-slot update
// rb_first: set by a new ray, cleared by its first TRV pass (never both at once:
// the slot of a new ray has no token in the step)
always @(posedge clk) begin
    if (new_fire)
        rb_first[new_slot] <= 1'b1;
    if (d_valid && d_ready && st == ST1_TRV)
        rb_first[slot] <= 1'b0;
end

endmodule

`resetall
