// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The short stack's next state (docs/traversal.md), combinational: one ray's
// stack after the pass's push or pop.  A pop leaves `pop_sp` entries, the
// index tni_stack_pop found; a push onto a full stack (`full`, also from
// tni_stack_pop) drops the oldest entry (entry 0) and sets the overflow flag.
// The caller never sets push and pop together.
module tni_stack_next #(
    parameter EXP_W = 8,
    parameter MAN_W = 23,
    parameter DEPTH = 8      // entries (>= 1)
) (
    input  wire [32*DEPTH-1:0]         sn,        // nodes, entry 0 the oldest
    input  wire [W*DEPTH-1:0]          se,        // entry distances
    input  wire [PW-1:0]               sp,        // entries in use
    input  wire                        ovf,
    input  wire                        push,
    input  wire [31:0]                 push_node,
    input  wire [W-1:0]                push_entry,
    input  wire                        full,
    input  wire                        pop,
    input  wire [PW-1:0]               pop_sp,
    output reg  [32*DEPTH-1:0]         n_sn,
    output reg  [W*DEPTH-1:0]          n_se,
    output reg  [PW-1:0]               n_sp,
    output reg                         n_ovf
);

localparam W  = EXP_W + MAN_W + 1;
localparam PW = $clog2(DEPTH + 1);

always @* begin
    n_sn  = sn;
    n_se  = se;
    n_sp  = sp;
    n_ovf = ovf;
    if (push) begin
        if (full) begin
            n_ovf = 1'b1;
            n_sn  = sn >> 32;
            n_se  = se >> W;
            n_sn[(DEPTH - 1) * 32 +: 32] = push_node;
            n_se[(DEPTH - 1) * W +: W]   = push_entry;
        end else begin
            n_sn[sp * 32 +: 32] = push_node;
            n_se[sp * W +: W]   = push_entry;
            n_sp = sp + 1'b1;
        end
    end
    if (pop)
        n_sp = pop_sp;
end

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// The caller never pushes and pops together, and `full` is sp == DEPTH.  Proven
// alone (F_TOP_TNI_STACK_NEXT, tb/formal) for every input, against the model's
// rule (model/traverse.py _Stack.push/pop) written entry by entry: a push onto
// a full stack shifts every entry down one, puts the new one on top and sets
// the flag; any other push writes entry sp; a pop leaves pop_sp entries.
`ifdef F_TOP_TNI_STACK_NEXT
`define TNI_STACK_CALLER assume
`else
`define TNI_STACK_CALLER assert
`endif
always @* begin
    `TNI_STACK_CALLER (!(push && pop));
    `TNI_STACK_CALLER (sp <= DEPTH && full == (sp == DEPTH));
    if (pop) `TNI_STACK_CALLER (pop_sp <= sp);
end
`undef TNI_STACK_CALLER
`ifdef F_TOP_TNI_STACK_NEXT
genvar fk;
for (fk = 0; fk < DEPTH; fk = fk + 1) begin : g_f_entry
    wire [31:0] node  = sn[fk * 32 +: 32];
    wire [W-1:0] entry = se[fk * W +: W];
    wire [31:0] above_n = fk + 1 < DEPTH ? sn[(fk + 1 < DEPTH ? fk + 1 : fk) * 32 +: 32] : 32'd0;
    wire [W-1:0] above_e = fk + 1 < DEPTH ? se[(fk + 1 < DEPTH ? fk + 1 : fk) * W +: W] : {W{1'b0}};
    wire top = fk == DEPTH - 1;
    always @*
        if (push && full) begin
            assert (n_sn[fk * 32 +: 32] == (top ? push_node : above_n));
            assert (n_se[fk * W +: W] == (top ? push_entry : above_e));
        end else if (push && fk == sp) begin
            assert (n_sn[fk * 32 +: 32] == push_node && n_se[fk * W +: W] == push_entry);
        end else begin
            assert (n_sn[fk * 32 +: 32] == node && n_se[fk * W +: W] == entry);
        end
end
always @* begin
    assert (n_ovf == (ovf || (push && full)));
    assert (n_sp == (pop ? pop_sp : push && !full ? sp + 1'b1 : sp));
    cover (push && full);
    cover (pop && pop_sp == 0 && sp == DEPTH);
end
`endif
`endif

endmodule

`resetall
