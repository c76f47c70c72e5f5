// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Step module of the two-AABB TRV (the paper's proposal), inside tni_trv: one
// pass per node visit.  C fetches a 64-byte two-BVH node, tests the ray against
// both child boxes at once (tni_ray_aabb2); D decides the next state, the
// rules of docs/traversal.md and model/traverse.py two_aabb().  Its state is
// the backtrack bit (S2 bus): a backtrack pass at a node, coming up from
// d_cur, goes down to the far child if it came from the near one and the far
// one was hit, else climbs on.
//
//   normal pass, hit (l, r)   inner / inner     visit the near child, push the far one
//                             leaf / inner      IST job for the leaf, continue at the inner child
//                             leaf / leaf       one IST job for both lists, pop after it
//                             one hit           visit it (inner) or IST job and pop (leaf)
//                             none              pop
//   backtrack pass            came from near, far hit: visit far; root: done; else climb
//
// A pop (the core resolves it): the top entry, a climb to the parent when the
// stack has overflowed before, or the end of the ray.
module tni_step_two #(
`include "tni_step_params.vh"
) (
`include "tni_step_ports.vh"
);

`define TNI_STEP_ARCH ARCH_TWO
`include "tni_step_head.vh"

localparam U_W = TOK_BITS + M2_BITS;   // what rides through the ray-AABB pipeline

// no per-slot state here (new rays, climbing pops), the fetch needs the token's node only
/* verilator lint_off UNUSEDSIGNAL */
wire unused_in = &{1'b0, new_fire, new_slot, a_tok};
/* verilator lint_on UNUSEDSIGNAL */

function [ST_W-1:0] state;
    input bt;
    begin
        state = {ST_W{1'b0}};
        state[S2_BT +: S2_BT_BITS] = bt;
    end
endfunction

// ---------------------------------------------------------------- stage A
assign a_addr   = cfg_node_base + (a_tok[TK_NODE +: TK_NODE_BITS] << $clog2(NODE_BITS / 8));
assign a_bypass = 1'b0;
assign r_bt     = r_state[S2_BT];

// ------------------------------------------------ stage C: dual ray-AABB
// (QUANT: the node's quantized child boxes decoded first, tni_qbox_dec)
wire [511:0] c_node;    // the node in its full layout (tni_layout.vh two_node or quant_node)
tni_unpack #(.REC(QUANT > 0 ? 2 : 0), .PACKED(PACKED), .EXP_W(EXP_W), .MAN_W(MAN_W),
             .QK(QUANT > 0 ? QUANT : 8), .BITS(NODE_BITS)) u_unpack (.s_rec(c_data), .m_rec(c_node));
localparam LCH_W = QUANT > 0 ? TNI_QUANT_NODE_LCHILD_W : TNI_TWO_NODE_LCHILD_W;
localparam RCH_W = QUANT > 0 ? TNI_QUANT_NODE_RCHILD_W : TNI_TWO_NODE_RCHILD_W;
localparam PAR_W = QUANT > 0 ? TNI_QUANT_NODE_PARENT_W : TNI_TWO_NODE_PARENT_W;
localparam LNUM  = QUANT > 0 ? 32 * TNI_QUANT_NODE_LPRIMS_NUM_W + TNI_QUANT_NODE_LPRIMS_NUM_LSB
                             : 32 * TNI_TWO_NODE_LPRIMS_NUM_W + TNI_TWO_NODE_LPRIMS_NUM_LSB;
localparam RNUM  = QUANT > 0 ? 32 * TNI_QUANT_NODE_RPRIMS_NUM_W + TNI_QUANT_NODE_RPRIMS_NUM_LSB
                             : 32 * TNI_TWO_NODE_RPRIMS_NUM_W + TNI_TWO_NODE_RPRIMS_NUM_LSB;
reg [U_W-1:0] c_user;
always @* begin
    c_user = {U_W{1'b0}};
    c_user[M2_BITS +: TOK_BITS] = c_tok;
    c_user[M2_LCH +: M2_LCH_BITS]   = c_node[32 * LCH_W +: 32];
    c_user[M2_RCH +: M2_RCH_BITS]   = c_node[32 * RCH_W +: 32];
    c_user[M2_PAR +: M2_PAR_BITS]   = c_node[32 * PAR_W +: 32];
    c_user[M2_LNUM +: M2_LNUM_BITS] = c_node[LNUM +: TNI_TWO_NODE_LPRIMS_NUM_BITS];
    c_user[M2_RNUM +: M2_RNUM_BITS] = c_node[RNUM +: TNI_TWO_NODE_RPRIMS_NUM_BITS];
end

// what the ray-AABB unit takes: the ray, the boxes, the sideband
localparam RAY_W = 11 * W;
wire [RAY_W-1:0] c_ray = {c_org_min, c_org_max, c_inv, c_tmin, c_tmax};
wire [RAY_W-1:0] b_ray;
wire [3*W-1:0]   b_lmin, b_lmax, b_rmin, b_rmax;
wire [U_W-1:0]   b_user;
wire             b_valid, b_ready;
generate
if (QUANT > 0) begin : g_quant
    tni_qbox_dec #(.EXP_W(EXP_W), .MAN_W(MAN_W), .QK(QUANT), .USER_W(RAY_W + U_W)) u_dec (
        .clk(clk), .rst(rst), .s_node(c_node), .s_user({c_ray, c_user}), .s_valid(c_valid),
        .s_ready(c_ready), .m_lmin(b_lmin), .m_lmax(b_lmax), .m_rmin(b_rmin), .m_rmax(b_rmax),
        .m_user({b_ray, b_user}), .m_valid(b_valid), .m_ready(b_ready));
end else begin : g_boxes
    assign b_lmin = {rec_f(c_node, TNI_TWO_NODE_LC_MIN_Z_W), rec_f(c_node, TNI_TWO_NODE_LC_MIN_Y_W), rec_f(c_node, TNI_TWO_NODE_LC_MIN_X_W)};
    assign b_lmax = {rec_f(c_node, TNI_TWO_NODE_LC_MAX_Z_W), rec_f(c_node, TNI_TWO_NODE_LC_MAX_Y_W), rec_f(c_node, TNI_TWO_NODE_LC_MAX_X_W)};
    assign b_rmin = {rec_f(c_node, TNI_TWO_NODE_RC_MIN_Z_W), rec_f(c_node, TNI_TWO_NODE_RC_MIN_Y_W), rec_f(c_node, TNI_TWO_NODE_RC_MIN_X_W)};
    assign b_rmax = {rec_f(c_node, TNI_TWO_NODE_RC_MAX_Z_W), rec_f(c_node, TNI_TWO_NODE_RC_MAX_Y_W), rec_f(c_node, TNI_TWO_NODE_RC_MAX_X_W)};
    assign {b_ray, b_user, b_valid} = {c_ray, c_user, c_valid};
    assign c_ready = b_ready;
end
endgenerate
wire [3*W-1:0] b_org_min, b_org_max, b_inv;
wire [W-1:0]   b_tmin, b_tmax;
assign {b_org_min, b_org_max, b_inv, b_tmin, b_tmax} = b_ray;

wire           hl_raw, hr_raw;
wire [W-1:0]   tl, tr;
wire [U_W-1:0] d_user;
tni_ray_aabb2 #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DIRECTED(DIRECTED), .BOX_ULPS(BOX_ULPS),
                .STAGES(BOX_STAGES), .USER_W(U_W)) u_box (
    .clk(clk), .rst(rst),
    .s_org_min(b_org_min), .s_org_max(b_org_max), .s_inv(b_inv), .s_tmin(b_tmin), .s_tmax(b_tmax),
    .s_lmin(b_lmin), .s_lmax(b_lmax), .s_rmin(b_rmin), .s_rmax(b_rmax),
    .s_user(b_user), .s_valid(b_valid), .s_ready(b_ready),
    .m_hit_l(hl_raw), .m_hit_r(hr_raw), .m_entry_l(tl), .m_entry_r(tr), .m_user(d_user),
    .m_valid(d_valid), .m_ready(d_ready));

// ------------------------------------------------ stage D: next state
assign d_tok = d_user[M2_BITS +: TOK_BITS];
wire [31:0] node = d_tok[TK_NODE +: TK_NODE_BITS];
wire [31:0] cur  = d_tok[TK_CUR +: TK_CUR_BITS];
wire        bt   = d_tok[TK_STATE + S2_BT];
wire [31:0] lch  = d_user[M2_LCH +: M2_LCH_BITS];
wire [31:0] rch  = d_user[M2_RCH +: M2_RCH_BITS];
wire [31:0] par  = d_user[M2_PAR +: M2_PAR_BITS];
wire [15:0] lnum = d_user[M2_LNUM +: M2_LNUM_BITS];
wire [15:0] rnum = d_user[M2_RNUM +: M2_RNUM_BITS];
wire        hl   = hl_raw && d_ok;
wire        hr   = hr_raw && d_ok;
wire        lleaf = lnum != 16'd0;
wire        rleaf = rnum != 16'd0;

wire left_first;
/* verilator lint_off UNUSEDSIGNAL */
wire unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_order (.a(tl), .b(tr), .le(left_first), .lt(unused_lt));
wire [31:0] near = left_first ? lch : rch;
wire [31:0] far  = left_first ? rch : lch;

assign d_push_node  = far;
assign d_push_entry = left_first ? tr : tl;
assign d_pop_par    = par;
assign d_bt_state   = state(1'b1);
assign d_kind       = bt ? K_BT : K_TRV;
assign d_hits       = {6'd0, hr, hl};
assign d_next       = x_node_n;

// the decision (tni_step_ports.vh d_*)
reg [31:0]      x_node_n, x_cur_n, x_jfirst;
reg [ST_W-1:0]  x_state_n;
reg [16:0]      x_jcount;
reg             x_ist, x_shd, x_push, x_pop;
reg [7:0]       x_act;
reg [N_CNT-1:0] x_cnt;
assign {d_node_n, d_state_n, d_cur_n, d_ist, d_jfirst, d_jcount, d_shd, d_act, d_push, d_pop, d_cnt}
     = {x_node_n, x_state_n, x_cur_n, x_ist, x_jfirst, x_jcount, x_shd, x_act, x_push, x_pop, x_cnt};

always @* begin
    x_node_n  = TNI_NULL;
    x_state_n = state(1'b0);
    x_cur_n   = TNI_NULL;
    x_ist     = 1'b0;
    x_jfirst  = lch;
    x_jcount  = {1'b0, lnum};
    x_shd     = 1'b0;
    x_act     = 8'd0;
    x_push    = 1'b0;
    x_pop     = 1'b0;
    x_cnt     = {N_CNT{1'b0}};
    x_cnt[CT_TRV_PASSES] = 1'b1;
    x_cnt[CT_BT_PASSES]  = bt;
    casez ({bt, hl, hr, lleaf, rleaf})
    5'b0_00_??: x_pop = 1'b1;                                          // no child hit
    5'b0_10_0?: x_node_n = lch;                                        // one inner child
    5'b0_01_?0: x_node_n = rch;
    5'b0_10_1?: begin x_ist = 1'b1; x_pop = 1'b1; end                 // one leaf
    5'b0_01_?1: begin x_ist = 1'b1; x_pop = 1'b1; x_jfirst = rch; x_jcount = {1'b0, rnum}; end
    5'b0_11_00: begin x_node_n = near; x_push = 1'b1; end              // both inner
    5'b0_11_10: begin x_ist = 1'b1; x_node_n = rch; end                // leaf and inner
    5'b0_11_01: begin x_ist = 1'b1; x_node_n = lch; x_jfirst = rch; x_jcount = {1'b0, rnum}; end
    5'b0_11_11: begin x_ist = 1'b1; x_pop = 1'b1;                       // both leaves: one job
                      x_jcount = {1'b0, lnum} + {1'b0, rnum}; end
    default: begin                                                       // backtrack pass
        if (!lleaf && !rleaf && near == cur && (left_first ? hr : hl)) begin
            x_node_n = far;
        end else if (par == TNI_NULL) begin
            x_shd = 1'b1;
            x_act = A_SHD;
        end else begin
            x_node_n  = par;
            x_state_n = state(1'b1);
            x_cur_n   = node;
            x_act     = A_BT;
        end
    end
    endcase
end

endmodule

`resetall
