// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The short stack as the TRV uses it, for tb/blocks/test_stack.py: the pop's
// search (tni_stack_pop) feeding the next state (tni_stack_next), both
// combinational.  A pass pushes or pops, never both.
module tni_stack_tb #(
    parameter EXP_W = 2,
    parameter MAN_W = 1,
    parameter DEPTH = 2
) (
    input  wire [32*DEPTH-1:0] sn,
    input  wire [W*DEPTH-1:0]  se,
    input  wire [PW-1:0]       sp,
    input  wire                ovf,
    input  wire [W-1:0]        tmax,
    input  wire                push,
    input  wire [31:0]         push_node,
    input  wire [W-1:0]        push_entry,
    input  wire                pop,
    output wire                found,
    output wire [31:0]         node,
    output wire [7:0]          npop,
    output wire [32*DEPTH-1:0] n_sn,
    output wire [W*DEPTH-1:0]  n_se,
    output wire [PW-1:0]       n_sp,
    output wire                n_ovf
);

localparam W  = EXP_W + MAN_W + 1;
localparam PW = $clog2(DEPTH + 1);

wire [PW-1:0] pop_sp;
wire          full;
tni_stack_pop #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DEPTH(DEPTH)) u_pop (
    .sn(sn), .se(se), .sp(sp), .tmax(tmax), .found(found), .node(node), .pop_sp(pop_sp),
    .npop(npop), .full(full));
tni_stack_next #(.EXP_W(EXP_W), .MAN_W(MAN_W), .DEPTH(DEPTH)) u_next (
    .sn(sn), .se(se), .sp(sp), .ovf(ovf), .push(push), .push_node(push_node),
    .push_entry(push_entry), .full(full), .pop(pop), .pop_sp(pop_sp), .n_sn(n_sn), .n_se(n_se),
    .n_sp(n_sp), .n_ovf(n_ovf));

endmodule

`resetall
