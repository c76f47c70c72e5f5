// SPDX-License-Identifier: MIT
// Where a pipelined datapath puts its registers: the one rule for each core,
// included by the core and by the unit around it (which carries the valid bits,
// tni_pipe LAT).  A unit with STAGES registers puts STAGES - 1 of them inside its
// core, at the core's cut points in the order below, and the last at its output.

// tni_ray_box_c, cut points in dataflow order:
//   0 inside the subtracts (tni_fpc_add CUT)   1 between the subtracts and the multiplies
//   2 inside the multiplies (tni_fpc_mul CUT)  3 between the multiplies and the min/max tree
//   4 between the min/max tree and the widening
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
