// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The short-stack rule both TRVs share (docs/traversal.md), combinational: one
// ray's stack, the pop it may do and the push it may do, in one pass.
//
// Pop: the topmost entry below `sp` whose entry distance is <= tmax (entries
// beyond tmax are skipped and removed); `found`, `node`, `npop` and `pop_sp`
// say what a pop would do and do not look at `pop`, so that the caller can
// decide on them in the same cycle.  Push: onto a full stack it drops the oldest
// entry (entry 0) and sets the overflow flag; `full` says it would.  The next
// stack follows `push` and `pop`, which the caller never sets together.
module tni_stack_next #(
    parameter EXP_W = 8,
    parameter MAN_W = 23,
    parameter DEPTH = 8      // entries (>= 1)
) (
    input  wire [32*DEPTH-1:0]         sn,        // nodes, entry 0 the oldest
    input  wire [W*DEPTH-1:0]          se,        // entry distances
    input  wire [PW-1:0]               sp,        // entries in use
    input  wire                        ovf,
    input  wire [W-1:0]                tmax,
    input  wire                        push,
    input  wire [31:0]                 push_node,
    input  wire [W-1:0]                push_entry,
    input  wire                        pop,
    output reg                         found,     // a pop finds an entry
    output wire [31:0]                 node,      // ... this one
    output wire [7:0]                  npop,      // entries a pop removes, skipped ones included
    output wire                        full,      // a push drops the oldest entry
    output reg  [32*DEPTH-1:0]         n_sn,
    output reg  [W*DEPTH-1:0]          n_se,
    output reg  [PW-1:0]               n_sp,
    output reg                         n_ovf
);

localparam W  = EXP_W + MAN_W + 1;
localparam PW = $clog2(DEPTH + 1);

wire [DEPTH-1:0] le;
/* verilator lint_off UNUSEDSIGNAL */
wire [DEPTH-1:0] unused_lt;
/* verilator lint_on UNUSEDSIGNAL */
genvar g;
generate
for (g = 0; g < DEPTH; g = g + 1) begin : g_le
    tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_le (
        .a(se[g * W +: W]), .b(tmax), .le(le[g]), .lt(unused_lt[g]));
end
endgenerate

reg [PW-1:0] pop_sp;
integer j;
always @* begin
    found  = 1'b0;
    pop_sp = {PW{1'b0}};
    for (j = 0; j < DEPTH; j = j + 1)
        if (j < sp && le[j]) begin
            found  = 1'b1;
            pop_sp = j[PW-1:0];
        end
end
assign node = sn[pop_sp * 32 +: 32];
assign npop = {{(8-PW){1'b0}}, sp - pop_sp};
assign full = {{(32-PW){1'b0}}, sp} == DEPTH;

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

endmodule

`resetall
