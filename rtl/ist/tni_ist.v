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
// list is a single IST step.  Every triangle of a job is tested, also after an
// any-hit ray has found one (the sequencer runs ahead of the result).
//
// Lanes (LANES > 1: hit under miss across jobs).  A job goes to the lane its
// first primitive's block names (blocks of 2^LANE_SHIFT primitives, dealt by
// the XOR of the block number's LANE_W-bit digits); each lane has its own job
// queues, sequencer and triangle port (tni_top gives each its own L1, of the
// lane's blocks).  In a lane, jobs and their triangles stay in order, so the
// ray data waits in a FIFO (JOBQ jobs a lane) until its last triangle enters
// the datapath; between lanes the datapath takes, each cycle, a triangle of
// whichever lane has one (round robin), so a lane waiting on a miss does not
// hold up the others, and the accept stage keeps a best hit per lane.  Results
// of different lanes may leave in another order than their jobs came: each
// carries its tag, and a ray has one job in flight at a time.
module tni_ist #(
    parameter EXP_W      = 8,    // exponent bits
    parameter MAN_W      = 23,   // fraction bits
    parameter TRI_TEST   = 0,    // 0 Moller-Trumbore, 1 watertight
    parameter IST_STAGES = `TNI_IST_STAGES(TRI_TEST),    // ray-triangle pipeline stages
    parameter TAG_W      = 8,    // job tag bits ({TRV, slot}), returned with the result
    parameter JOBQ       = 32,   // jobs queued and in flight per lane (power of two)
    parameter PACKED     = 0,    // triangle storage: 0 full, 1 packed (the stride of
                                 // tri_req_addr; tri_rsp_data is the full record, tni_unpack)
    parameter LANES      = 1,    // job lanes, each with its triangle port: 1, 2 or 4
    parameter LANE_SHIFT = 6     // a lane's blocks: 2^LANE_SHIFT primitives (LANES > 1)
) (
    input  wire                        clk,
    input  wire                        rst,
    input  wire [31:0]                 cfg_tri_base,   // byte address of the triangle region
    input  wire [JOB_BITS+TAG_W-1:0]   s_job,
    input  wire                        s_job_valid,
    output wire                        s_job_ready,
    // a triangle port per lane (lane l: bits [l*32 +: 32], [l], [l*512 +: 512])
    output wire [LANES*32-1:0]         tri_req_addr,
    output wire [LANES-1:0]            tri_req_user,   // last triangle of its job
    output wire [LANES-1:0]            tri_req_valid,
    input  wire [LANES-1:0]            tri_req_ready,
    input  wire [LANES*512-1:0]        tri_rsp_data,
    input  wire [LANES-1:0]            tri_rsp_user,
    input  wire [LANES-1:0]            tri_rsp_valid,
    output wire [LANES-1:0]            tri_rsp_ready,
    output wire [RES_BITS+TAG_W-1:0]   m_res,
    output wire                        m_res_valid,
    input  wire                        m_res_ready,
    output reg  [31:0]                 cnt_tests,
    output reg  [31:0]                 cnt_jobs
);

localparam W = EXP_W + MAN_W + 1;
localparam LANE_W = LANES > 1 ? $clog2(LANES) : 1;

`include "tni_layout.vh"
`include "tni_bus.vh"
`include "tni_bus_ist.vh"

localparam RAYD_W = JRAY_BITS + TAG_W;   // the job's ray, and its tag above
localparam TRI_BITS = tni_triangle_bits(PACKED, EXP_W + MAN_W + 1);   // a stored triangle (not W: yosys 0.23)
localparam [W-1:0] F_INF = {1'b0, {EXP_W{1'b1}}, {MAN_W{1'b0}}};
localparam DPIN_W = RAYD_W + 512 + 1;    // what a lane offers the datapath: ray and tag, triangle, last

generate
if (JOBQ < 2 || (JOBQ & (JOBQ - 1)) != 0) begin : g_bad_jobq
    tni_ist_JOBQ_must_be_a_power_of_two_of_at_least_2 u_error ();
end
if (TRI_TEST != 0 && TRI_TEST != 1) begin : g_bad_tri_test
    tni_ist_TRI_TEST_must_be_0_or_1 u_error ();
end
if (LANES != 1 && LANES != 2 && LANES != 4) begin : g_bad_lanes
    tni_ist_LANES_must_be_1_2_or_4 u_error ();
end
if (LANE_SHIFT < 0 || LANE_SHIFT > 24) begin : g_bad_lane_shift
    tni_ist_LANE_SHIFT_must_be_0_to_24 u_error ();
end
endgenerate

// the lane of a job: the XOR of its first primitive's block number's digits
function [LANE_W-1:0] lane_of(input [31:0] first);
    integer b;
    reg [31:0] blk;
    begin
        blk = first >> LANE_SHIFT;
        lane_of = {LANE_W{1'b0}};
        for (b = 0; b < 32; b = b + LANE_W)
            lane_of = lane_of ^ blk[b +: LANE_W];
    end
endfunction

// --------------------------------------------------------------- job input
// With lanes, the job waits in a skid buffer (its s_ready registered), where
// its lane is worked out; with one lane it goes straight to the queues.
wire [JOB_BITS+TAG_W-1:0] ji_job;
wire                      ji_valid, ji_ready;
generate
if (LANES > 1) begin : g_jin
    tni_skid #(.WIDTH(JOB_BITS + TAG_W)) u_jin (
        .clk(clk), .rst(rst), .s_data(s_job), .s_valid(s_job_valid), .s_ready(s_job_ready),
        .m_data(ji_job), .m_valid(ji_valid), .m_ready(ji_ready));
end else begin : g_jin1
    assign ji_job      = s_job;
    assign ji_valid    = s_job_valid;
    assign s_job_ready = ji_ready;
end
endgenerate
wire [LANE_W-1:0] ji_lane = LANES > 1 ? lane_of(ji_job[JB_LIST + JL_FIRST +: JL_FIRST_BITS]) : {LANE_W{1'b0}};
wire [RAYD_W-1:0] jd_in   = {ji_job[JOB_BITS +: TAG_W], ji_job[JB_RAY +: JB_RAY_BITS]};
wire job_fire = ji_valid && ji_ready;

// ------------------------------------------------- lanes: queues, sequencer
// Per lane: the job's list (u_jq) and its ray (u_jd, then a register stage, so
// that the datapath starts from registers rather than from the queue's read);
// the sequencer walks the list at the queue's head, one triangle request a
// cycle, from a register stage (the L1's lookup then starts from registers,
// not after the queue's read and two adders).
wire [LANES-1:0]        lane_ready;       // the lane's queues can take a job
wire [LANES*DPIN_W-1:0] lane_in;          // what each lane offers the datapath
wire [LANES-1:0]        lane_in_valid, lane_in_ready;
/* verilator lint_off UNUSEDSIGNAL */     // the profile's probes (tb_tni.v)
wire [LANES-1:0]        jq_valid, jd_valid;
/* verilator lint_on UNUSEDSIGNAL */
assign ji_ready = lane_ready[ji_lane];

genvar gl;
generate
for (gl = 0; gl < LANES; gl = gl + 1) begin : g_lane
    wire        jq_ready, jd_ready, jf_valid, jf_ready, seq_last, jq_pop, jd_pop;
    wire [JLIST_BITS-1:0] jq_out;
    wire [RAYD_W-1:0] jd_out, jf_out;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [$clog2(JOBQ):0] jq_count;
    wire [$clog2(JOBQ):0] jd_count;
    /* verilator lint_on UNUSEDSIGNAL */
    wire push = job_fire && ji_lane == gl;
    assign lane_ready[gl] = jq_ready && jd_ready;

    tni_fifo #(.WIDTH(JLIST_BITS), .DEPTH(JOBQ)) u_jq (
        .clk(clk), .rst(rst), .s_data(ji_job[JB_LIST +: JB_LIST_BITS]),
        .s_valid(push), .s_ready(jq_ready),
        .m_data(jq_out), .m_valid(jq_valid[gl]), .m_ready(jq_pop), .count(jq_count));
    tni_fifo #(.WIDTH(RAYD_W), .DEPTH(JOBQ)) u_jd (
        .clk(clk), .rst(rst), .s_data(jd_in), .s_valid(push), .s_ready(jd_ready),
        .m_data(jf_out), .m_valid(jf_valid), .m_ready(jf_ready), .count(jd_count));
    tni_stage #(.WIDTH(RAYD_W)) u_jd_head (
        .clk(clk), .rst(rst), .s_data(jf_out), .s_valid(jf_valid), .s_ready(jf_ready),
        .m_data(jd_out), .m_valid(jd_valid[gl]), .m_ready(jd_pop));

    reg  [16:0] idx;
    wire [31:0] q_first = jq_out[JL_FIRST +: JL_FIRST_BITS];
    wire [16:0] q_count = jq_out[JL_COUNT +: JL_COUNT_BITS];
    wire [31:0] prim    = q_first + {15'd0, idx};
    wire        seq_ready;
    wire        seq_fire = jq_valid[gl] && seq_ready;
    assign seq_last = idx == q_count - 1'b1;
    assign jq_pop   = seq_fire && seq_last;
    tni_stage #(.WIDTH(33)) u_req (
        .clk(clk), .rst(rst),
        .s_data({seq_last, cfg_tri_base + (prim << $clog2(TRI_BITS / 8))}),
        .s_valid(jq_valid[gl]), .s_ready(seq_ready),
        .m_data({tri_req_user[gl], tri_req_addr[gl*32 +: 32]}), .m_valid(tri_req_valid[gl]),
        .m_ready(tri_req_ready[gl]));

    always @(posedge clk) begin
        if (seq_fire)
            idx <= seq_last ? 17'd0 : idx + 1'b1;
        if (rst) idx <= 17'd0;
    end

    // the lane offers its head job's ray with its next triangle; the job's ray
    // leaves with its last triangle
    assign lane_in[gl*DPIN_W +: DPIN_W] = {tri_rsp_user[gl], tri_rsp_data[gl*512 +: 512], jd_out};
    assign lane_in_valid[gl] = jd_valid[gl] && tri_rsp_valid[gl];
    assign tri_rsp_ready[gl] = lane_in_ready[gl];
    assign jd_pop = lane_in_ready[gl] && tri_rsp_valid[gl] && tri_rsp_user[gl];
end
endgenerate

// the datapath's input: one lane's triangle a cycle, round robin over the lanes
// that have one (the grant held while refused: the valid/ready rule); with
// lanes, from a register stage after the choice
wire [DPIN_W-1:0] dp_in, dp_q;
wire [LANE_W-1:0] dp_lane, dp_lane_q;
wire              dp_in_valid, dp_in_ready, dp_q_valid;
wire              dp_s_ready;
tni_arb #(.N(LANES), .WIDTH(DPIN_W)) u_lane_arb (
    .clk(clk), .rst(rst), .s_data(lane_in), .s_valid(lane_in_valid), .s_ready(lane_in_ready),
    .m_data(dp_in), .m_index(dp_lane), .m_valid(dp_in_valid), .m_ready(dp_in_ready));
generate
if (LANES > 1) begin : g_dpin
    tni_stage #(.WIDTH(DPIN_W + LANE_W)) u_dpin (
        .clk(clk), .rst(rst), .s_data({dp_lane, dp_in}), .s_valid(dp_in_valid), .s_ready(dp_in_ready),
        .m_data({dp_lane_q, dp_q}), .m_valid(dp_q_valid), .m_ready(dp_s_ready));
end else begin : g_dpin1
    assign {dp_lane_q, dp_q} = {dp_lane, dp_in};
    assign dp_q_valid  = dp_in_valid;
    assign dp_in_ready = dp_s_ready;
end
endgenerate
wire [RAYD_W-1:0] jd_out   = dp_q[0 +: RAYD_W];
wire [511:0]      tri_data = dp_q[RAYD_W +: 512];
wire              tri_last = dp_q[RAYD_W + 512];

// -------------------------------------------------------------- datapath
wire [3*W-1:0] v0 = {rec_f(tri_data, TNI_TRIANGLE_V0_Z_W), rec_f(tri_data, TNI_TRIANGLE_V0_Y_W), rec_f(tri_data, TNI_TRIANGLE_V0_X_W)};
wire [3*W-1:0] v1 = {rec_f(tri_data, TNI_TRIANGLE_V1_Z_W), rec_f(tri_data, TNI_TRIANGLE_V1_Y_W), rec_f(tri_data, TNI_TRIANGLE_V1_X_W)};
wire [3*W-1:0] v2 = {rec_f(tri_data, TNI_TRIANGLE_V2_Z_W), rec_f(tri_data, TNI_TRIANGLE_V2_Y_W), rec_f(tri_data, TNI_TRIANGLE_V2_X_W)};
wire [31:0] prim_id = tri_data[32 * TNI_TRIANGLE_PRIM_ID_W +: 32];

wire [TAG_W-1:0] jd_tag = jd_out[JRAY_BITS +: TAG_W];
reg  [ISTU_BITS-1:0] dp_user;
always @* begin
    dp_user = {ISTU_BITS{1'b0}};
    dp_user[IU_TAG +: IU_TAG_BITS]   = jd_tag;
    dp_user[IU_ANY +: IU_ANY_BITS]   = jd_out[JR_ANY];
    dp_user[IU_LAST +: IU_LAST_BITS] = tri_last;
    dp_user[IU_PRIM +: IU_PRIM_BITS] = prim_id;
    dp_user[IU_LANE +: IU_LANE_BITS] = dp_lane_q;
end
wire dp_fire = dp_q_valid && dp_s_ready;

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
    .s_valid(dp_q_valid), .s_ready(dp_s_ready),
    .m_ok(m_ok), .m_accept(m_accept), .m_t(m_t), .m_u(m_u), .m_v(m_v), .m_user(m_user),
    .m_valid(m_valid), .m_ready(m_ready));

// --------------------------------------------------------- accept stage
wire [TAG_W-1:0] m_tag  = m_user[IU_TAG +: IU_TAG_BITS];
wire             m_any  = m_user[IU_ANY];
wire             m_last = m_user[IU_LAST];
wire [31:0]      m_prim = m_user[IU_PRIM +: IU_PRIM_BITS];

wire [LANE_W-1:0] m_lane = m_user[IU_LANE +: IU_LANE_BITS];

// the best candidate so far of the job in the datapath, per lane
// (flat vectors, not arrays: flip-flops with a mux, never a register-file macro)
reg  [LANES-1:0]    b_valid;
reg  [LANES*W-1:0]  b_t, b_u, b_v;
reg  [LANES*32-1:0] b_prim;
wire                bl_valid = b_valid[m_lane];
wire [W-1:0]        bl_t = b_t[m_lane * W +: W];
wire             closer;
/* verilator lint_off UNUSEDSIGNAL */
wire         unused_le;
wire         unused_ok = m_ok;
wire [2:0]   res_count;
/* verilator lint_on UNUSEDSIGNAL */
tni_fpc_le #(.EXP_W(EXP_W), .MAN_W(MAN_W)) u_closer (.a(m_t), .b(bl_t), .le(unused_le), .lt(closer));

wire take = m_accept && (!bl_valid || (!m_any && closer));
wire res_ready;
assign m_ready = !m_last || res_ready;
wire m_fire = m_valid && m_ready;

wire             r_found = bl_valid || take;
wire [31:0]      r_prim  = take ? m_prim : bl_valid ? b_prim[m_lane * 32 +: 32] : TNI_NULL;
wire [W-1:0]     r_t     = take ? m_t : bl_valid ? bl_t : F_INF;
wire [W-1:0]     r_u     = take ? m_u : bl_valid ? b_u[m_lane * W +: W] : {W{1'b0}};
wire [W-1:0]     r_v     = take ? m_v : bl_valid ? b_v[m_lane * W +: W] : {W{1'b0}};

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
            b_valid[m_lane] <= 1'b0;
        end else if (take) begin
            b_valid[m_lane] <= 1'b1;
            b_t[m_lane * W +: W]     <= m_t;
            b_u[m_lane * W +: W]     <= m_u;
            b_v[m_lane * W +: W]     <= m_v;
            b_prim[m_lane * 32 +: 32] <= m_prim;
        end
    end
    if (dp_fire)  cnt_tests <= cnt_tests + 1'b1;
    if (job_fire) cnt_jobs  <= cnt_jobs + 1'b1;
    if (rst) begin
        b_valid   <= {LANES{1'b0}};
        cnt_tests <= 32'd0;
        cnt_jobs  <= 32'd0;
    end
end

`ifdef TNI_CHECKS
// ---------------------------------------------------------------- checks
// The streams keep the valid/ready rule (the triangle ports' of every lane); the counters never wrap; every job
// has at least one triangle.  A job of count 0 is the caller's error (the TRV
// sends a leaf's count, and 0 marks an inner node): the sequencer would take it
// for 2^17 triangles, so this check stops the simulation on it.
tni_stream_prop #(.WIDTH(JOB_BITS + TAG_W)) f_job (
    .clk(clk), .rst(rst), .data(s_job), .valid(s_job_valid), .ready(s_job_ready));
genvar fl;
for (fl = 0; fl < LANES; fl = fl + 1) begin : g_f_lane
    tni_stream_prop #(.WIDTH(33)) f_req (
        .clk(clk), .rst(rst), .data({tri_req_user[fl], tri_req_addr[fl*32 +: 32]}),
        .valid(tri_req_valid[fl]), .ready(tri_req_ready[fl]));
    tni_stream_prop #(.WIDTH(513)) f_rsp (
        .clk(clk), .rst(rst), .data({tri_rsp_user[fl], tri_rsp_data[fl*512 +: 512]}),
        .valid(tri_rsp_valid[fl]), .ready(tri_rsp_ready[fl]));
end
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
