// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Step module of the single-pipeline TRV (the paper's baseline, DESIGN section
// 5), inside tni_trv: one ray-AABB unit over 32-byte classic nodes, so a ray
// passes the pipeline once per state (S1 bus st), the rules of
// docs/traversal.md and model/traverse.py single_pipeline():
//
//   TRV   fetch the node: leaf test, child and parent pointers (the very first
//         pass also tests the root's own box; a miss ends the ray).  A leaf goes
//         to the IST and pops at the bottom of this pass.
//   LCHD  fetch the left child, test its box.
//   RCHD  fetch the right child (left + 1), test its box.
//   POST  near child first and push the far one, the one hit child, or pop.
//         It needs no record and passes the L1 without a lookup; a backtrack
//         POST fetches its node for the parent pointer it may climb to.
//
// The hits and entry distances of LCHD and RCHD wait in this module's per-slot
// registers for POST, with the node's left child and parent.  Backtracking
// (short stack) is LCHD, RCHD, POST at p = parent(cur).  p's left child is cur's
// left sibling: the classic layout puts left children at odd indices (root
// alone at 0), so it is (cur - 1) | 1 and needs no fetch of p.
module tni_step_single #(
`include "tni_step_params.vh"
) (
`include "tni_step_ports.vh"
);

`define TNI_STEP_ARCH ARCH_SINGLE
`include "tni_step_head.vh"

localparam U_W = TOK_BITS + M1_BITS;   // what rides through the ray-AABB pipeline

// the single pipeline's IST step carries no backtrack bit
/* verilator lint_off UNUSEDSIGNAL */
wire unused_in = &{1'b0, r_state};
/* verilator lint_on UNUSEDSIGNAL */

function [ST_W-1:0] state;
    input [1:0] st;
    input       bt;
    begin
        state = {ST_W{1'b0}};
        state[S1_ST +: S1_ST_BITS] = st;
        state[S1_BT +: S1_BT_BITS] = bt;
    end
endfunction

// ------------------------------------------------------- per-slot state
reg         rb_first [0:SLOTS-1];   // the next TRV pass is the ray's first (root box)
reg [31:0]  rb_child [0:SLOTS-1];   // left child of the node the ray is at
reg [31:0]  rb_par   [0:SLOTS-1];   // parent of that node (from its TRV pass)
reg         rb_hl    [0:SLOTS-1];   // LCHD / RCHD results for POST
reg         rb_hr    [0:SLOTS-1];
reg [W-1:0] rb_tl    [0:SLOTS-1];
reg [W-1:0] rb_tr    [0:SLOTS-1];

// ---------------------------------------------------------------- stage A
// what the pass fetches: TRV and a backtrack POST their node, LCHD and RCHD a child
wire [SW-1:0] a_slot  = a_tok[TK_SLOT +: TK_SLOT_BITS];
wire [31:0]   a_node  = a_tok[TK_NODE +: TK_NODE_BITS];
wire [1:0]    a_st    = a_tok[TK_STATE + S1_ST +: S1_ST_BITS];
wire          a_bt    = a_tok[TK_STATE + S1_BT];
wire [31:0]   a_child = rb_child[a_slot];
wire [31:0]   a_fetch = a_st == ST1_LCHD ? a_child : a_st == ST1_RCHD ? a_child + 32'd1 : a_node;

assign a_bypass = a_st == ST1_POST && !a_bt;
assign a_addr   = cfg_node_base + (a_fetch << $clog2(TNI_CLASSIC_NODE_WORDS * 4));
assign r_bt     = 1'b0;

// ------------------------------------------------ stage C: ray-AABB
wire [3*W-1:0] c_bmin, c_bmax;
wire [31:0]    c_child, c_par;
wire [7:0]     c_count;
tni_classic_dec #(.W(W), .NODE_BITS(NODE_BITS)) u_dec (
    .rec(c_data), .bmin(c_bmin), .bmax(c_bmax), .child(c_child), .count(c_count), .par(c_par));
// the slot's own state is read here and rides with the token to D: D's
// decision then starts from registers (only this token's D changes it)
wire [SW-1:0] c_slot = c_tok[TK_SLOT +: TK_SLOT_BITS];
wire c_near_l;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_order (
    .a(rb_tl[c_slot]), .b(rb_tr[c_slot]), .le(c_near_l), .lt(unused_lt));
reg [U_W-1:0] c_user;
always @* begin
    c_user = {U_W{1'b0}};
    c_user[M1_BITS +: TOK_BITS]       = c_tok;
    c_user[M1_CHILD +: M1_CHILD_BITS] = c_child;
    c_user[M1_COUNT +: M1_COUNT_BITS] = c_count;
    c_user[M1_PAR +: M1_PAR_BITS]     = c_par;
    c_user[M1_LC +: M1_LC_BITS]       = rb_child[c_slot];
    c_user[M1_NEARL]                  = c_near_l;
    c_user[M1_HL]                     = rb_hl[c_slot];
    c_user[M1_HR]                     = rb_hr[c_slot];
    c_user[M1_FIRST]                  = rb_first[c_slot];
end

wire           h_raw;
wire [W-1:0]   e;
wire [U_W-1:0] d_user;
tni_ray_aabb1 #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS),
                .STAGES(BOX_STAGES), .USER_W(U_W)) u_box (
    .clk(clk), .rst(rst),
    .s_org_min(c_org_min), .s_org_max(c_org_max), .s_inv(c_inv), .s_tmin(c_tmin), .s_tmax(c_tmax),
    .s_bmin(c_bmin), .s_bmax(c_bmax), .s_user(c_user), .s_valid(c_valid), .s_ready(c_ready),
    .m_hit(h_raw), .m_entry(e), .m_user(d_user), .m_valid(d_valid), .m_ready(d_ready));

// ------------------------------------------------ stage D: next state
assign d_tok = d_user[M1_BITS +: TOK_BITS];
wire [SW-1:0] slot  = d_tok[TK_SLOT +: TK_SLOT_BITS];
wire [31:0]   node  = d_tok[TK_NODE +: TK_NODE_BITS];
wire [31:0]   cur   = d_tok[TK_CUR +: TK_CUR_BITS];
wire [1:0]    st    = d_tok[TK_STATE + S1_ST +: S1_ST_BITS];
wire          bt    = d_tok[TK_STATE + S1_BT];
wire [31:0]   child = d_user[M1_CHILD +: M1_CHILD_BITS];   // of the fetched record
wire [7:0]    count = d_user[M1_COUNT +: M1_COUNT_BITS];
wire [31:0]   par   = d_user[M1_PAR +: M1_PAR_BITS];
// a POST pass's box result is not looked at (in a bypass it is undefined)
wire          h     = h_raw && d_ok && st != ST1_POST;
// POST: the node's children and the LCHD / RCHD results, read at C
wire [31:0]   p_lc  = d_user[M1_LC +: M1_LC_BITS];
wire          p_hl  = d_user[M1_HL];
wire          p_hr  = d_user[M1_HR];
wire          near_l = d_user[M1_NEARL];
wire          first  = d_user[M1_FIRST];

assign d_bt_state = state(ST1_LCHD, 1'b1);
assign d_jfirst   = child;
assign d_jcount   = {9'd0, count};

// the decision (tni_step_ports.vh d_*), the per-slot state's next left child
wire [1:0]  st_n;
/* verilator lint_off UNUSEDSIGNAL */   // N_CNT of its 32 bits
wire [31:0] cnt;
/* verilator lint_on UNUSEDSIGNAL */
wire        bt_n, set_child;
wire [31:0] lc_n;
tni_step1_decide #(.W(W), .LEAF_POP(1)) u_decide (
    .st(st), .bt(bt), .first(first), .h(h), .count(count), .child(child), .par(par),
    .node(node), .cur(cur), .lc(p_lc), .hl(p_hl), .hr(p_hr), .tl(rb_tl[slot]), .tr(rb_tr[slot]),
    .near_l(near_l), .post_par(rb_par[slot]),
    .node_n(d_node_n), .st_n(st_n), .bt_n(bt_n), .cur_n(d_cur_n), .ist(d_ist), .shd(d_shd),
    .act(d_act), .push(d_push), .push_node(d_push_node), .push_entry(d_push_entry),
    .pop(d_pop), .pop_par(d_pop_par), .hits(d_hits), .next(d_next), .set_lc(set_child), .lc_n(lc_n),
    .kind(d_kind), .cnt(cnt));
assign d_state_n = state(st_n, bt_n);
assign d_cnt = cnt[N_CNT-1:0];

// ------------------------------------------------------- per-slot update
wire d_fire = d_valid && d_ready;
always @(posedge clk) begin
    // rb_first: set by a new ray, cleared by its first TRV pass (never both at once:
    // the slot of a new ray has no token in D)
    if (new_fire)
        rb_first[new_slot] <= 1'b1;
    if (d_fire) begin
        if (st == ST1_TRV) begin
            rb_first[slot] <= 1'b0;
            rb_par[slot]   <= par;
        end
        if (st == ST1_LCHD) begin
            rb_hl[slot] <= h;
            rb_tl[slot] <= e;
        end
        if (st == ST1_RCHD) begin
            rb_hr[slot] <= h;
            rb_tr[slot] <= e;
        end
        if (set_child)                  // tni_step1_decide lc_n
            rb_child[slot] <= lc_n;
    end
end

endmodule

`resetall
