// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// A quantized two-BVH node -> its two child boxes in the box format, as
// model/bvh.py decode_quant computes them: per axis the node stores its frame's
// origin (a box-format value) and step 2^e (a biased exponent), per child plane
// a QK-bit count q; a plane is origin + q * 2^e, rounded down for the min planes
// and up for the max planes, so that the decoded box holds the child's own.
// q * 2^e is exact in the box format (QK <= MAN_W + 1, e + QK - 1 in range: the
// model's quantizer sees to it), so a plane costs one add (tni_fpc_add, cut in
// two halves).  Two cycles: the count's conversion and the add's first half, a
// register, the second half, the output register.
module tni_qbox_dec #(
    parameter EXP_W  = 8,   // box format
    parameter MAN_W  = 15,
    parameter QK     = 8,   // count bits (2..MAN_W + 1)
    parameter USER_W = 1    // sideband bits carried alongside, in order
) (
    input  wire                         clk,
    input  wire                         rst,
    input  wire [511:0]                 s_node,    // the node, full layout (tni_unpack REC 2)
    input  wire [USER_W-1:0]            s_user,
    input  wire                         s_valid,
    output wire                         s_ready,
    output wire [3*(EXP_W+MAN_W+1)-1:0] m_lmin,    // vectors x | y << W | z << 2W
    output wire [3*(EXP_W+MAN_W+1)-1:0] m_lmax,
    output wire [3*(EXP_W+MAN_W+1)-1:0] m_rmin,
    output wire [3*(EXP_W+MAN_W+1)-1:0] m_rmax,
    output wire [USER_W-1:0]            m_user,
    output wire                         m_valid,
    input  wire                         m_ready
);

localparam W  = EXP_W + MAN_W + 1;
localparam SH = MAN_W + QK;          // a count shifted up to the significand's top
`include "tni_layout.vh"
`include "tni_bus.vh"                // RM_* rounding modes

generate
if (QK < 2 || QK > MAN_W + 1 || QK > 16 || EXP_W > 8) begin : g_bad
    tni_qbox_dec_QK_must_be_2_to_MAN_W_plus_1_and_EXP_W_at_most_8 u_error ();
end
endgenerate

// the bit of count i (lc min xyz, lc max xyz, rc min xyz, rc max xyz) in the node
function integer qpos;
    input integer i;
    begin
        case (i)
            0:  qpos = 32 * TNI_QUANT_NODE_LC_MIN_X_W + TNI_QUANT_NODE_LC_MIN_X_LSB;
            1:  qpos = 32 * TNI_QUANT_NODE_LC_MIN_Y_W + TNI_QUANT_NODE_LC_MIN_Y_LSB;
            2:  qpos = 32 * TNI_QUANT_NODE_LC_MIN_Z_W + TNI_QUANT_NODE_LC_MIN_Z_LSB;
            3:  qpos = 32 * TNI_QUANT_NODE_LC_MAX_X_W + TNI_QUANT_NODE_LC_MAX_X_LSB;
            4:  qpos = 32 * TNI_QUANT_NODE_LC_MAX_Y_W + TNI_QUANT_NODE_LC_MAX_Y_LSB;
            5:  qpos = 32 * TNI_QUANT_NODE_LC_MAX_Z_W + TNI_QUANT_NODE_LC_MAX_Z_LSB;
            6:  qpos = 32 * TNI_QUANT_NODE_RC_MIN_X_W + TNI_QUANT_NODE_RC_MIN_X_LSB;
            7:  qpos = 32 * TNI_QUANT_NODE_RC_MIN_Y_W + TNI_QUANT_NODE_RC_MIN_Y_LSB;
            8:  qpos = 32 * TNI_QUANT_NODE_RC_MIN_Z_W + TNI_QUANT_NODE_RC_MIN_Z_LSB;
            9:  qpos = 32 * TNI_QUANT_NODE_RC_MAX_X_W + TNI_QUANT_NODE_RC_MAX_X_LSB;
            10: qpos = 32 * TNI_QUANT_NODE_RC_MAX_Y_W + TNI_QUANT_NODE_RC_MAX_Y_LSB;
            default: qpos = 32 * TNI_QUANT_NODE_RC_MAX_Z_W + TNI_QUANT_NODE_RC_MAX_Z_LSB;
        endcase
    end
endfunction

// the origin's and the step's word and bit of axis a
function integer opos;
    input integer a;
    opos = 32 * (a == 0 ? TNI_QUANT_NODE_ORG_X_W : a == 1 ? TNI_QUANT_NODE_ORG_Y_W : TNI_QUANT_NODE_ORG_Z_W);
endfunction
function integer epos;
    input integer a;
    epos = a == 0 ? 32 * TNI_QUANT_NODE_EXP_X_W + TNI_QUANT_NODE_EXP_X_LSB
         : a == 1 ? 32 * TNI_QUANT_NODE_EXP_Y_W + TNI_QUANT_NODE_EXP_Y_LSB
         :          32 * TNI_QUANT_NODE_EXP_Z_W + TNI_QUANT_NODE_EXP_Z_LSB;
endfunction

// q * 2^(e - bias) as a box-format value: exponent e + msb(q), the bits below the
// msb as the fraction; +0 for q = 0
function [W-1:0] step_val;
    input [QK-1:0]    q;
    input [EXP_W-1:0] e;
    integer           i;
    reg   [EXP_W-1:0] m;
    /* verilator lint_off UNUSEDSIGNAL */   // the leading one and above
    reg   [SH-1:0]    sh;
    /* verilator lint_on UNUSEDSIGNAL */
    begin
        m = {EXP_W{1'b0}};
        sh = {{MAN_W{1'b0}}, q};
        for (i = 1; i < QK; i = i + 1)
            if (q[i]) m = i[EXP_W-1:0];
        for (i = 0; i < QK; i = i + 1)
            if (m == i[EXP_W-1:0]) sh = {{MAN_W{1'b0}}, q} << (MAN_W - i);
        step_val = q == {QK{1'b0}} ? {W{1'b0}} : {1'b0, e + m, sh[MAN_W-1:0]};
    end
endfunction

wire en;
wire [12*W-1:0] plane;    // the 12 decoded planes, in count order
genvar g;
generate
for (g = 0; g < 12; g = g + 1) begin : g_plane
    localparam integer A = g % 3;
    wire [W-1:0] org  = s_node[opos(A) +: W];
    wire [W-1:0] step = step_val(s_node[qpos(g) +: QK], s_node[epos(A) +: EXP_W]);
    tni_fpc_add #(.EXP_W(EXP_W), .MAN_W(MAN_W), .CUT(1)) u_add (
        .clk(clk), .en(en), .a(org), .b(step), .sub(1'b0),
        .rm((g / 3) % 2 == 0 ? RM_RDN : RM_RUP), .y(plane[g*W +: W]));
end
endgenerate

// the sideband waits for the adds' register
wire [USER_W-1:0] user_d;
tni_preg #(.WIDTH(USER_W), .ON(1), .N(1)) u_duser (.clk(clk), .en(en), .d(s_user), .q(user_d));

tni_pipe #(.WIDTH(USER_W + 12 * W), .STAGES(1), .LAT(1)) u_pipe (
    .clk(clk), .rst(rst), .en(en),
    .s_data({user_d, plane}), .s_valid(s_valid), .s_ready(s_ready),
    .m_data({m_user, m_rmax, m_rmin, m_lmax, m_lmin}), .m_valid(m_valid), .m_ready(m_ready)
);

/* verilator lint_off UNUSEDSIGNAL */   // the node's links and the bits between its fields
wire unused_node = &{1'b0, s_node};
/* verilator lint_on UNUSEDSIGNAL */

endmodule

`resetall
