// SPDX-License-Identifier: MIT
// Where a pipelined datapath puts its registers: the one rule for each core,
// included by the core and by the unit around it (which carries the valid bits,
// tni_pipe LAT).  A unit with STAGES registers puts STAGES - 1 of them inside its
// core, at the core's cut points in the order below, and the last at its output.

// tni_ray_box_c, cut points in dataflow order:
//   0 inside the subtracts (tni_fpc_add CUT)   1 between the subtracts and the multiplies
//   2 inside the multiplies (tni_fpc_mul CUT)  3 between the multiplies and the min/max tree
//   4 between the min/max tree's two levels
//   5 between the widening and the compare
// taken in the order 3, 1, 4, 2, 0, 5 (each next one splits the longest stage
// left, as make timing measured them on Nangate45)
function automatic [5:0] tni_box_cuts;
    input integer stages;
    integer n;
    begin
        n = stages - 1;
        tni_box_cuts = 6'b000000;
        if (n >= 1) tni_box_cuts[3] = 1'b1;
        if (n >= 2) tni_box_cuts[1] = 1'b1;
        if (n >= 3) tni_box_cuts[4] = 1'b1;
        if (n >= 4) tni_box_cuts[2] = 1'b1;
        if (n >= 5) tni_box_cuts[0] = 1'b1;
        if (n >= 6) tni_box_cuts[5] = 1'b1;
    end
endfunction

// registers the cuts add
function automatic integer tni_ncuts;
    input [31:0] cuts;
    integer i;
    begin
        tni_ncuts = 0;
        for (i = 0; i < 32; i = i + 1)
            tni_ncuts = tni_ncuts + cuts[i];
    end
endfunction

// registers among cut points lo..hi of a mask (an operand that skips them waits
// this many cycles)
function automatic integer tni_span;
    input [63:0]  cuts;
    input integer lo;
    input integer hi;
    integer i;
    begin
        tni_span = 0;
        for (i = 0; i < 64; i = i + 1)
            if (i >= lo && i <= hi)
                tni_span = tni_span + cuts[i];
    end
endfunction

// A datapath that is a chain of nseg segments with cut points between them (cut
// point k after segment k): the cut points, at most ncuts, that make the longest
// stage (the sum of its segments' delays, 12-bit fields of wts, segment 0 lowest)
// shortest.  Binary search on that length, each probe a greedy fill.
function automatic [63:0] tni_partition;
    input [64*12-1:0] wts;
    input integer     nseg;
    input integer     ncuts;
    integer lo, hi, mid, i, acc, w;
    reg [63:0] mask;
    begin
        lo = 0;
        hi = 0;
        for (i = 0; i < nseg; i = i + 1) begin
            w = {20'd0, wts[i*12 +: 12]};
            hi = hi + w;
            if (w > lo) lo = w;
        end
        // the shortest longest-stage that ncuts registers reach: in [lo, hi]
        for (i = 0; i < 24; i = i + 1) begin
            if (lo < hi) begin
                mid = (lo + hi) / 2;
                if (tni_greedy_count(wts, nseg, mid) <= ncuts) hi = mid;
                else lo = mid + 1;
            end
        end
        mask = 64'd0;
        acc = 0;
        for (i = 0; i < nseg; i = i + 1) begin
            w = {20'd0, wts[i*12 +: 12]};
            if (i > 0 && acc + w > hi) begin
                mask[i-1] = 1'b1;
                acc = 0;
            end
            acc = acc + w;
        end
        tni_partition = mask;
    end
endfunction

// registers a greedy fill needs so that no stage is longer than len
function automatic integer tni_greedy_count;
    input [64*12-1:0] wts;
    input integer     nseg;
    input integer     len;
    integer i, acc, w;
    begin
        tni_greedy_count = 0;
        acc = 0;
        for (i = 0; i < nseg; i = i + 1) begin
            w = {20'd0, wts[i*12 +: 12]};
            if (i > 0 && acc + w > len) begin
                tni_greedy_count = tni_greedy_count + 1;
                acc = 0;
            end
            acc = acc + w;
        end
    end
endfunction

// tni_tri_mt_c / tni_tri_wt_c: the test as a chain of segments, cut point k
// after segment k (P = MAN_W + 1 quotient bits in the reciprocal):
//   Moller-Trumbore                        watertight
//   0-1   e1, e2, tv (subtract: A, B)      0-1   A, B, C (subtract)
//   2-5   pv, qv (cross: mul A B, sub A B) 2     the lanes in k's order (select)
//   6-11  det, u, v, t numerators (dot:    3-4   shear multiplies (mul A, B)
//         mul, add, add)                   5-6   2D coordinates (subtract)
//   12    reciprocal: first remainder      7-10  edge functions (mul, subtract)
//   13..12+P  one quotient bit each        11-14 det, T (add and mul; add)
//   13+P  reciprocal rounding              15-16 T (add)
//   +1,+2 t, u, v (multiply A, B)          17..18+P  reciprocal as on the left
//   +3,+4 u + v (add A, B)                 +1,+2 t, u, v (multiply A, B)
//   +5    the verdicts and the acceptance  +3    the verdicts and the
//         compares (no cut after)                acceptance (no cut after)
// Segment delays (ps) are make timing's Nangate45 figures for the 8/23 cores
// (tni_fpc_add halves 1.65 / 1.60 ns, tni_fpc_mul 1.50 / 1.50 ns); one quotient
// bit 0.62 ns and the lane select 0.7 ns, from the first timing of the whole
// datapaths (a 3-bit stage of the reciprocal took 2.03 ns with its registers, the
// lane select and a multiply half 2.36 ns); tni_partition places STAGES - 1
// registers on them.
localparam [11:0] TNI_T_ADD_A = 12'd1650, TNI_T_ADD_B = 12'd1600, TNI_T_MUL_A = 12'd1500,
                  TNI_T_MUL_B = 12'd1500, TNI_T_RCP_FIRST = 12'd350, TNI_T_RCP_BIT = 12'd620,
                  TNI_T_RCP_ROUND = 12'd900, TNI_T_LANE = 12'd700, TNI_T_VERDICT = 12'd700;

function automatic integer tni_ist_nseg;
    input integer tri_test;
    input integer man_w;
    begin
        tni_ist_nseg = tri_test != 0 ? man_w + 1 + 22 : man_w + 1 + 19;
    end
endfunction

function automatic [64*12-1:0] tni_ist_weights;
    input integer tri_test;
    input integer man_w;
    integer i, j, r;
    reg [64*12-1:0] w;
    begin
        w = {(64*12){1'b0}};
        r = tri_test != 0 ? 17 : 12;   // the reciprocal's first segment
        // the FP levels ahead of the reciprocal, as the table above lists them;
        // watertight has the lane select at 2 and everything after it one later
        for (i = 0; i < r; i = i + 1) begin
            j = (tri_test != 0 && i >= 2) ? i - 1 : i;   // the Moller-Trumbore position
            w[i*12 +: 12] = (tri_test != 0 && i == 2) ? TNI_T_LANE :
                            (j == 2 || j == 6) ? TNI_T_MUL_A : (j == 3 || j == 7) ? TNI_T_MUL_B :
                            (j % 2 == 0) ? TNI_T_ADD_A : TNI_T_ADD_B;
        end
        w[r*12 +: 12] = TNI_T_RCP_FIRST;
        for (i = r + 1; i <= r + man_w + 1; i = i + 1)
            w[i*12 +: 12] = TNI_T_RCP_BIT;
        w[(r+man_w+2)*12 +: 12] = TNI_T_RCP_ROUND;
        w[(r+man_w+3)*12 +: 12] = TNI_T_MUL_A;
        w[(r+man_w+4)*12 +: 12] = TNI_T_MUL_B;
        if (tri_test != 0) begin
            w[(r+man_w+5)*12 +: 12] = TNI_T_VERDICT;
        end else begin
            w[(r+man_w+5)*12 +: 12] = TNI_T_ADD_A;
            w[(r+man_w+6)*12 +: 12] = TNI_T_ADD_B;
            w[(r+man_w+7)*12 +: 12] = TNI_T_VERDICT;
        end
        tni_ist_weights = w;
    end
endfunction

// the IST's cut points for STAGES pipeline registers (the last one after the core)
function automatic [63:0] tni_ist_cuts;
    input integer tri_test;
    input integer man_w;
    input integer stages;
    begin
        tni_ist_cuts = tni_partition(tni_ist_weights(tri_test, man_w),
                                     tni_ist_nseg(tri_test, man_w), stages - 1);
    end
endfunction

// tni_fpc_rcp alone (tni_fp_rcp): STAGES - 1 registers on its P + 2 segments
// (first remainder, one per quotient bit, rounding), the last one at the output
function automatic [31:0] tni_rcp_cuts;
    input integer man_w;
    input integer stages;
    integer i;
    reg [64*12-1:0] w;
    /* verilator lint_off UNUSEDSIGNAL */
    reg [63:0] cuts;   // at most P + 1 < 32 cut points
    /* verilator lint_on UNUSEDSIGNAL */
    begin
        w = {(64*12){1'b0}};
        w[0 +: 12] = TNI_T_RCP_FIRST;
        for (i = 1; i <= man_w + 1; i = i + 1)
            w[i*12 +: 12] = TNI_T_RCP_BIT;
        w[(man_w+2)*12 +: 12] = TNI_T_RCP_ROUND;
        cuts = tni_partition(w, man_w + 3, stages - 1);
        tni_rcp_cuts = cuts[31:0];
    end
endfunction
