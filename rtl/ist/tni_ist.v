// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none
`include "tni_defaults.vh"

// Intersection unit (IST): takes jobs (a ray and a primitive list) from every
// TRV, fetches the triangles through its L1 one per cycle, tests them in the
// pipelined ray-triangle datapath and returns one result per job, tagged with
// the TRV and slot it came from.
//
// A job is tested against the tmax and hit flag it brought; the accept stage
// at the end keeps the first candidate of smallest t (closest hit) or the
// first accepted one (any hit): the same choice as model/traverse.py, where a
// list is a single IST step.  Jobs and their triangles stay in order, so the
// ray data waits in a FIFO (JOBQ jobs) until its last triangle enters the
// datapath.  Every triangle of a job is tested, also after an any-hit ray has
// found one (the sequencer runs ahead of the result).
module tni_ist #(
    parameter EXP_W      = 8,    // exponent bits
    parameter MAN_W      = 23,   // fraction bits
    parameter TRI_TEST   = 0,    // 0 Moller-Trumbore, 1 watertight
    parameter IST_STAGES = `TNI_IST_STAGES(TRI_TEST),    // ray-triangle pipeline stages
    parameter TAG_W      = 8,    // job tag bits ({TRV, slot}), returned with the result
    parameter JOBQ       = 32,   // jobs queued and in flight in the unit (power of two)
    parameter PACKED     = 0     // triangle storage: 0 full, 1 packed (the stride of
                                 // tri_req_addr; tri_rsp_data is the full record, tni_unpack)
) (
    input  wire                        clk,
    input  wire                        rst,
    input  wire [31:0]                 cfg_tri_base,   // byte address of the triangle region
    input  wire [JOB_BITS+TAG_W-1:0]   s_job,
    input  wire                        s_job_valid,
    output wire                        s_job_ready,
    output wire [31:0]                 tri_req_addr,
    output wire                        tri_req_user,   // last triangle of its job
    output wire                        tri_req_valid,
    input  wire                        tri_req_ready,
    input  wire [511:0]                tri_rsp_data,
    input  wire                        tri_rsp_user,
    input  wire                        tri_rsp_valid,
    output wire                        tri_rsp_ready,
    output wire [RES_BITS+TAG_W-1:0]   m_res,
    output wire                        m_res_valid,
    input  wire                        m_res_ready,
    output reg  [31:0]                 cnt_tests,
    output reg  [31:0]                 cnt_jobs
);

localparam W = EXP_W + MAN_W + 1;

`include "tni_layout.vh"
`include "tni_bus.vh"
`include "tni_bus_ist.vh"

localparam RAYD_W = JRAY_BITS + TAG_W;   // the job's ray, and its tag above
localparam TRI_BITS = tni_triangle_bits(PACKED, EXP_W + MAN_W + 1);   // a stored triangle (not W: yosys 0.23)
localparam [W-1:0] F_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};

generate
if (JOBQ < 2 || (JOBQ & (JOBQ - 1)) != 0) begin : g_bad_jobq
    tni_ist_JOBQ_must_be_a_power_of_two_of_at_least_2 u_error ();
end
if (TRI_TEST != 0 && TRI_TEST != 1) begin : g_bad_tri_test
    tni_ist_TRI_TEST_must_be_0_or_1 u_error ();
end
endgenerate

// ------------------------------------------------------------ job queues
wire        jq_ready, jq_valid, jd_ready, jd_valid, jf_valid, jf_ready;
wire [JLIST_BITS-1:0] jq_out;
wire [RAYD_W-1:0] jd_in  = {s_job[JOB_BITS +: TAG_W], s_job[JB_RAY +: JB_RAY_BITS]};
wire [RAYD_W-1:0] jd_out, jf_out;
wire        seq_last, jq_pop, jd_pop;
/* verilator lint_off UNUSEDSIGNAL */
wire [$clog2(JOBQ):0] jq_count;
wire [$clog2(JOBQ):0] jd_count;
/* verilator lint_on UNUSEDSIGNAL */

assign s_job_ready = jq_ready && jd_ready;
wire job_fire = s_job_valid && s_job_ready;

tni_fifo #(.WIDTH(JLIST_BITS), .DEPTH(JOBQ)) u_jq (
    .clk(clk), .rst(rst), .s_data(s_job[JB_LIST +: JB_LIST_BITS]),
    .s_valid(job_fire), .s_ready(jq_ready),
    .m_data(jq_out), .m_valid(jq_valid), .m_ready(jq_pop), .count(jq_count));
tni_fifo #(.WIDTH(RAYD_W), .DEPTH(JOBQ)) u_jd (
    .clk(clk), .rst(rst), .s_data(jd_in), .s_valid(job_fire), .s_ready(jd_ready),
    .m_data(jf_out), .m_valid(jf_valid), .m_ready(jf_ready), .count(jd_count));
// the ray at the queue's head waits in a register stage, so that the datapath's
// first stage starts from registers rather than from the queue's read
tni_stage #(.WIDTH(RAYD_W)) u_jd_head (
    .clk(clk), .rst(rst), .s_data(jf_out), .s_valid(jf_valid), .s_ready(jf_ready),
    .m_data(jd_out), .m_valid(jd_valid), .m_ready(jd_pop));

// ------------------------------------------------------------- sequencer
reg  [16:0] idx;
wire [31:0] q_first = jq_out[JL_FIRST +: JL_FIRST_BITS];
wire [16:0] q_count = jq_out[JL_COUNT +: JL_COUNT_BITS];
wire [31:0] prim    = q_first + {15'd0, idx};

// a triangle's request leaves from a register stage: the L1's lookup then
// starts from registers, not after the queue's read and two adders
wire        seq_ready;
wire        seq_fire = jq_valid && seq_ready;
assign seq_last = idx == q_count - 1'b1;
assign jq_pop   = seq_fire && seq_last;
tni_stage #(.WIDTH(33)) u_req (
    .clk(clk), .rst(rst),
    .s_data({seq_last, cfg_tri_base + (prim << $clog2(TRI_BITS / 8))}),
    .s_valid(jq_valid), .s_ready(seq_ready),
    .m_data({tri_req_user, tri_req_addr}), .m_valid(tri_req_valid), .m_ready(tri_req_ready));

always @(posedge clk) begin
    if (seq_fire)
        idx <= seq_last ? 17'd0 : idx + 1'b1;
    if (rst) idx <= 17'd0;
end

// -------------------------------------------------------------- datapath
wire [3*W-1:0] v0 = {rec_f(tri_rsp_data, TNI_TRIANGLE_V0_Z_W), rec_f(tri_rsp_data, TNI_TRIANGLE_V0_Y_W), rec_f(tri_rsp_data, TNI_TRIANGLE_V0_X_W)};
wire [3*W-1:0] v1 = {rec_f(tri_rsp_data, TNI_TRIANGLE_V1_Z_W), rec_f(tri_rsp_data, TNI_TRIANGLE_V1_Y_W), rec_f(tri_rsp_data, TNI_TRIANGLE_V1_X_W)};
wire [3*W-1:0] v2 = {rec_f(tri_rsp_data, TNI_TRIANGLE_V2_Z_W), rec_f(tri_rsp_data, TNI_TRIANGLE_V2_Y_W), rec_f(tri_rsp_data, TNI_TRIANGLE_V2_X_W)};
wire [31:0] prim_id = tri_rsp_data[32 * TNI_TRIANGLE_PRIM_ID_W +: 32];

wire [TAG_W-1:0] jd_tag = jd_out[JRAY_BITS +: TAG_W];
reg  [ISTU_BITS-1:0] dp_user;
always @* begin
    dp_user = {ISTU_BITS{1'b0}};
    dp_user[IU_TAG +: IU_TAG_BITS]   = jd_tag;
    dp_user[IU_ANY +: IU_ANY_BITS]   = jd_out[JR_ANY];
    dp_user[IU_LAST +: IU_LAST_BITS] = tri_rsp_user;
    dp_user[IU_PRIM +: IU_PRIM_BITS] = prim_id;
end
wire dp_s_ready;
wire dp_fire = tri_rsp_valid && jd_valid && dp_s_ready;
assign tri_rsp_ready = jd_valid && dp_s_ready;
assign jd_pop        = dp_fire && tri_rsp_user;

wire             m_ok, m_accept, m_valid, m_ready;
wire [W-1:0]     m_t, m_u, m_v;
wire [ISTU_BITS-1:0] m_user;

tni_ist_dp #(.EXP_W(EXP_W), .MAN_W(MAN_W), .TRI_TEST(TRI_TEST), .STAGES(IST_STAGES),
             .USER_W(ISTU_BITS)) u_dp (
    .clk(clk), .rst(rst),
    .s_org(jd_out[JR_ORG +: JR_ORG_BITS]), .s_dir(jd_out[JR_DIR +: JR_DIR_BITS]),
    .s_k(jd_out[JR_K +: JR_K_BITS]), .s_shear(jd_out[JR_SHEAR +: JR_SHEAR_BITS]),
    .s_v0(v0), .s_v1(v1), .s_v2(v2),
    .s_tmin(jd_out[JR_TMIN +: JR_TMIN_BITS]), .s_tmax(jd_out[JR_TMAX +: JR_TMAX_BITS]),
    .s_has_hit(jd_out[JR_HAS]), .s_any_hit(jd_out[JR_ANY]),
    .s_user(dp_user),
    .s_valid(tri_rsp_valid && jd_valid), .s_ready(dp_s_ready),
    .m_ok(m_ok), .m_accept(m_accept), .m_t(m_t), .m_u(m_u), .m_v(m_v), .m_user(m_user),
    .m_valid(m_valid), .m_ready(m_ready));

// --------------------------------------------------------- accept stage
wire [TAG_W-1:0] m_tag  = m_user[IU_TAG +: IU_TAG_BITS];
wire             m_any  = m_user[IU_ANY];
wire             m_last = m_user[IU_LAST];
wire [31:0]      m_prim = m_user[IU_PRIM +: IU_PRIM_BITS];

reg          b_valid;
reg [W-1:0]  b_t, b_u, b_v;
reg [31:0]   b_prim;
wire         closer;
/* verilator lint_off UNUSEDSIGNAL */
wire         unused_le;
wire         unused_ok = m_ok;
wire [2:0]   res_count;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_closer (.a(m_t), .b(b_t), .le(unused_le), .lt(closer));

wire take = m_accept && (!b_valid || (!m_any && closer));
wire res_ready;
assign m_ready = !m_last || res_ready;
wire m_fire = m_valid && m_ready;

wire             r_found = b_valid || take;
wire [31:0]      r_prim  = take ? m_prim : b_valid ? b_prim : TNI_NULL;
wire [W-1:0]     r_t     = take ? m_t : b_valid ? b_t : F_INF;
wire [W-1:0]     r_u     = take ? m_u : b_valid ? b_u : {W{1'b0}};
wire [W-1:0]     r_v     = take ? m_v : b_valid ? b_v : {W{1'b0}};

reg [RES_BITS-1:0] res;
always @* begin
    res = {RES_BITS{1'b0}};
    res[XB_FOUND]                = r_found;
    res[XB_PRIM +: XB_PRIM_BITS] = r_prim;
    res[XB_T +: XB_T_BITS]       = r_t;
    res[XB_U +: XB_U_BITS]       = r_u;
    res[XB_V +: XB_V_BITS]       = r_v;
end
tni_fifo #(.WIDTH(RES_BITS + TAG_W), .DEPTH(4)) u_res (
    .clk(clk), .rst(rst), .s_data({m_tag, res}),
    .s_valid(m_valid && m_last), .s_ready(res_ready),
    .m_data(m_res), .m_valid(m_res_valid), .m_ready(m_res_ready), .count(res_count));

always @(posedge clk) begin
    if (m_fire) begin
        if (m_last) begin
            b_valid <= 1'b0;
        end else if (take) begin
            b_valid <= 1'b1;
            b_t     <= m_t;
            b_u     <= m_u;
            b_v     <= m_v;
            b_prim  <= m_prim;
        end
    end
    if (dp_fire)  cnt_tests <= cnt_tests + 1'b1;
    if (job_fire) cnt_jobs  <= cnt_jobs + 1'b1;
    if (rst) begin
        b_valid   <= 1'b0;
        cnt_tests <= 32'd0;
        cnt_jobs  <= 32'd0;
    end
end

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// The four streams keep the valid/ready rule; the counters never wrap; every job
// has at least one triangle.  A job of count 0 is the caller's error (the TRV
// sends a leaf's count, and 0 marks an inner node): the sequencer would take it
// for 2^17 triangles, so this check stops the simulation on it.
tni_stream_prop #(.WIDTH(JOB_BITS + TAG_W)) f_job (
    .clk(clk), .rst(rst), .data(s_job), .valid(s_job_valid), .ready(s_job_ready));
tni_stream_prop #(.WIDTH(33)) f_req (
    .clk(clk), .rst(rst), .data({tri_req_user, tri_req_addr}), .valid(tri_req_valid), .ready(tri_req_ready));
tni_stream_prop #(.WIDTH(513)) f_rsp (
    .clk(clk), .rst(rst), .data({tri_rsp_user, tri_rsp_data}), .valid(tri_rsp_valid), .ready(tri_rsp_ready));
tni_stream_prop #(.WIDTH(RES_BITS + TAG_W)) f_res (
    .clk(clk), .rst(rst), .data(m_res), .valid(m_res_valid), .ready(m_res_ready));
always @*
    if (!rst) begin
        if (s_job_valid) assert (s_job[JB_LIST + JL_COUNT +: JL_COUNT_BITS] != 17'd0);
        if (dp_fire)  assert (cnt_tests != 32'hFFFF_FFFF);
        if (job_fire) assert (cnt_jobs != 32'hFFFF_FFFF);
    end
`endif

endmodule

`resetall
