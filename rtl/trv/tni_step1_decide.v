// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The single pipeline's next-state decision (docs/traversal.md, model/traverse.py
// single_pipeline()), combinational: one pass of state st at `node` and what it
// decides.  Both single-pipeline step modules use it: the lean one
// (tni_step_single, which keeps a ray's per-state data in per-slot registers)
// and the paper-style one (tni_step_paper, which carries it in the token).
//
//   TRV   the first pass tests the root's box (a miss ends the ray); a leaf sends
//         an IST job and pops at the bottom of this pass (LEAF_POP = 1), or
//         continues after the job with a POST pass at the leaf that finds no
//         child hit and so pops (LEAF_POP = 0, the paper's Figure 3: the stack
//         operation lives in the last sub-pipeline); an inner node: LCHD.
//   LCHD  -> RCHD -> POST, carrying the backtrack bit.
//   POST  near child first and push the far one, the one hit child, or pop;
//         a backtrack POST goes down to the far child if it came up from the
//         near one and the far one was hit, else climbs to `par` (done at the root).
//
// lc_n: the left child the ray's next passes need (a TRV pass at an inner node
// sets it from the record; a climb to the parent, and a pop, which may climb,
// to our left sibling); set_lc says it changes.  The caller keeps it, with the
// child hits and entries.
module tni_step1_decide #(
    parameter W        = 32,   // entry distance bits (the box format)
    parameter LEAF_POP = 1     // 1: a leaf's TRV pass pops; 0: a POST pass after the IST pops
) (
    input  wire [1:0]   st,        // ST1_*
    input  wire         bt,        // a backtrack pass
    input  wire         first,     // the ray's first TRV pass (the root's box)
    input  wire         h,         // the pass's box hit (its ray is valid; not in POST)
    input  wire [7:0]   count,     // of the fetched record: primitives (0: inner)
    input  wire [31:0]  child,     // of the fetched record: left child or first primitive
    input  wire [31:0]  par,       // of the fetched record: parent
    input  wire [31:0]  node,      // the token's node and cur
    input  wire [31:0]  cur,
    input  wire [31:0]  lc,        // the ray's per-state data: the node's left child,
    input  wire         hl,        // the LCHD and RCHD hits and entries,
    input  wire         hr,
    input  wire [W-1:0] tl,
    input  wire [W-1:0] tr,
    input  wire         near_l,    // tl <= tr
    input  wire [31:0]  post_par,  // the parent a non-backtrack POST's pop climbs to
    output reg  [31:0]  node_n,
    output reg  [1:0]   st_n,
    output reg          bt_n,
    output reg  [31:0]  cur_n,
    output reg          ist,
    output reg          shd,
    output reg  [7:0]   act,
    output reg          push,
    output wire [31:0]  push_node,
    output wire [W-1:0] push_entry,
    output reg          pop,
    output reg  [31:0]  pop_par,
    output reg  [7:0]   hits,
    output reg  [31:0]  next,
    output reg          set_lc,
    output reg  [31:0]  lc_n,
    output wire [2:0]   kind,      // the trace record's K_*
    output reg  [31:0]  cnt        // the counters the pass increments (CT_* bits, N_CNT of them)
);

`include "tni_layout.vh"
`include "tni_bus.vh"

wire [31:0] rc   = lc + 32'd1;
wire [31:0] near = near_l ? lc : rc;
wire [31:0] far  = near_l ? rc : lc;
// a climb to the parent is a backtrack pass there; its left child is our left sibling
wire [31:0] sibling = (node - 32'd1) | 32'd1;

assign push_node  = far;
assign push_entry = near_l ? tr : tl;
assign kind       = st == ST1_TRV ? K_TRV : st == ST1_LCHD ? K_LCHD : st == ST1_RCHD ? K_RCHD : K_POST;

generate
if (N_CNT > 32) begin : g_bad_cnt
    tni_step1_decide_needs_N_CNT_at_most_32 u_error ();
end
endgenerate
always @* begin
    cnt = 32'd0;
    cnt[CT_TRV_PASSES]  = st == ST1_TRV;
    cnt[CT_LCHD_PASSES] = st == ST1_LCHD;
    cnt[CT_RCHD_PASSES] = st == ST1_RCHD;
    cnt[CT_POST_PASSES] = st == ST1_POST;
    cnt[CT_BT_PASSES]   = st == ST1_POST && bt;
end

always @* begin
    node_n  = node;
    st_n    = ST1_TRV;
    bt_n    = 1'b0;
    cur_n   = TNI_NULL;
    ist     = 1'b0;
    shd     = 1'b0;
    act     = 8'd0;
    push    = 1'b0;
    pop     = 1'b0;
    pop_par = par;
    hits    = 8'd0;
    next    = TNI_NULL;
    set_lc  = 1'b0;
    lc_n    = child;
    case (st)
    ST1_TRV: begin
        if (first)
            hits = {7'd0, h};
        if (first && !h) begin              // the root's box is missed
            shd = 1'b1;
            act = A_SHD;
        end else if (count != 8'd0) begin   // a leaf: IST job, then pop
            ist = 1'b1;
            if (LEAF_POP != 0) begin
                pop = 1'b1;
            end else begin                  // ... in a POST pass here after the job
                st_n = ST1_POST;
                next = node;
            end
        end else begin                      // inner: test the children
            st_n   = ST1_LCHD;
            next   = node;
            set_lc = 1'b1;
        end
    end
    ST1_LCHD, ST1_RCHD: begin
        st_n  = st == ST1_LCHD ? ST1_RCHD : ST1_POST;
        bt_n  = bt;
        cur_n = cur;
        hits  = {7'd0, h};
        act   = bt ? A_BT : 8'd0;
        next  = st == ST1_LCHD ? lc : rc;
    end
    default: begin   // ST1_POST
        hits = {6'd0, hr, hl};
        if (!bt) begin
            if (hl && hr)  begin node_n = near; push = 1'b1; end
            else if (hl)   node_n = lc;
            else if (hr)   node_n = rc;
            else begin     pop = 1'b1; pop_par = post_par; end
            next = node_n;
        end else if (near == cur && (near_l ? hr : hl)) begin
            node_n = far;                   // backtrack down to the far child
            next   = far;
        end else if (par == TNI_NULL) begin
            shd = 1'b1;
            act = A_SHD;
        end else begin                      // climb to the parent
            node_n = par;
            st_n   = ST1_LCHD;
            bt_n   = 1'b1;
            cur_n  = node;
            act    = A_BT;
            next   = par;
            set_lc = 1'b1;
            lc_n   = sibling;
        end
    end
    endcase
    // a pop sets the left sibling whatever the core's pop finds: a climb to the
    // parent needs it, and a found entry or a finished ray starts over with a
    // TRV pass, which sets it before anything reads it
    if (pop) begin
        set_lc = 1'b1;
        lc_n   = sibling;
    end
end

endmodule

`resetall
