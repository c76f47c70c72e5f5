// SPDX-License-Identifier: MIT
// The port list of every step module (tni_step_two, tni_step_single): the one
// definition of the interface between the TRV core (tni_trv) and a step.  A
// step module includes it as its port list and defines W, SW, ST_W, NODE_BITS,
// TOK_BITS and N_CNT (tni_bus*.vh) in its body.  docs/rtl.md describes it.
    input  wire                  clk,
    input  wire                  rst,
    input  wire [31:0]           cfg_node_base,   // byte address of the architecture's BVH
    // stage A: the token A chose, a cycle later (the core's a0) -> the fetch
    input  wire [TOK_BITS-1:0]   a_tok,
    output wire [31:0]           a_addr,
    output wire                  a_bypass,        // the L1 passes it on without a lookup
    input  wire                  new_fire,        // a new ray takes slot new_slot
    input  wire [SW-1:0]         new_slot,
    // stage C: the node record and the ray's box-test fields (core's ray buffer)
    input  wire [NODE_BITS-1:0]  c_data,
    input  wire [TOK_BITS-1:0]   c_tok,
    input  wire                  c_valid,
    output wire                  c_ready,
    input  wire [3*W-1:0]        c_org_min,   // the origin of the min planes (tni_ray_box_c)
    input  wire [3*W-1:0]        c_org_max,   // and of the max planes
    input  wire [3*W-1:0]        c_inv,
    input  wire [W-1:0]          c_tmin,
    input  wire [W-1:0]          c_tmax,
    // stage D: the pass and its decision; the core completes it with the pop
    output wire [TOK_BITS-1:0]   d_tok,
    output wire                  d_valid,
    input  wire                  d_ready,
    input  wire                  d_ok,            // the ray is valid (ROBUSTNESS B9)
    output wire [31:0]           d_node_n,        // next token (when no pop)
    output wire [ST_W-1:0]       d_state_n,
    output wire [31:0]           d_cur_n,
    output wire                  d_ist,           // an IST job: its primitive list
    output wire [31:0]           d_jfirst,
    output wire [16:0]           d_jcount,
    output wire                  d_shd,           // the ray is done (after the job, if any)
    output wire [7:0]            d_act,           // its own A_* bits (SHD, BT)
    output wire                  d_push,
    output wire [31:0]           d_push_node,
    output wire [W-1:0]          d_push_entry,
    output wire                  d_pop,
    output wire [31:0]           d_pop_par,       // where a pop that finds nothing climbs
    output wire [ST_W-1:0]       d_bt_state,      // ... in this state
    output wire [2:0]            d_kind,          // trace record: K_*, hit bits, next node
    output wire [7:0]            d_hits,
    output wire [31:0]           d_next,
    output wire [N_CNT-1:0]      d_cnt,           // counters this pass increments (CT_*)
    // IST results: the continuation state -> the IST step is a backtrack step
    input  wire [ST_W-1:0]       r_state,
    output wire                  r_bt
