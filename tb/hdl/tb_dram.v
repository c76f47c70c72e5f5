// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// Behavioural DRAM timing for the benches (not synthesised): when each accepted
// line request's data is ready, in request order, 512 requests in flight.  The
// data itself is the bench's (it reads its memory at the request and queues the
// line at wr_idx; the response is the line at rd_idx).
//
// Two models, chosen per run by the plusarg +dram_model (tb/tni/dram.py writes
// every plusarg of a run; the definitions and the LPDDR3 preset live there):
//
//   0, fixed: line k of a burst occupies the data bus for `lat_cpl` cycles and
//      arrives `lat` cycles after its bus slot, plus a random jitter of up to
//      `jit` cycles (the bench's model until now, and still its default);
//   1, lpddr: channels x banks with one open row each (open-page policy), the
//      requests served first come first served, per bank
//        row hit   READ                          (tCCD on the channel's data bus)
//        row empty ACT, tRCD, READ               (tRRD and tFAW between ACTs)
//        row miss  PRE (tRAS, tRTP), tRP, ACT, tRCD, READ
//      then RL tCK to the data and the line's burst on the channel's data bus
//      (in request order: a READ issues when the bus will be free for its data),
//      plus the controller's latency.  An all-bank refresh of tRFC every tREFI,
//      the same instants on every channel, closes the rows: a READ that falls in
//      one, or that finds its bank's row closed by one since the bank's last
//      READ, takes an ACT after the refresh's end (checked at the READ; the ACT
//      before it is not).  Times are picoseconds, commands on DRAM clock edges.
//      Address map, line granularity: row | bank | column | channel.
//
// Counters: row hits, misses (another row open) and empties (no row open, a
// refresh's closing included), the data buses' busy picoseconds, requests a
// refresh moved.
module tb_dram #(
    parameter LINE_BYTES = 64
) (
    input  wire        clk,
    input  wire        rst,
    input  wire [63:0] cycle,
    input  wire        req_fire,     // a request accepted this cycle
    input  wire [31:0] req_addr,     // its byte address
    input  wire        rsp_fire,     // the head response taken this cycle
    input  wire [31:0] lat,          // fixed model: cycles
    input  wire [31:0] lat_cpl,      // fixed model: bus cycles per line
    input  wire [31:0] jit,          // fixed model: jitter bound, cycles
    input  wire [31:0] rnd,          // fixed model: a random word, a new one every cycle
    output wire        full,         // 512 requests in flight: accept none
    output wire        head_ready,   // the oldest request's data is ready
    output wire [8:0]  wr_idx,       // where the request accepted now queues its line
    output wire [8:0]  rd_idx,       // the head's line
    output reg  [63:0] lines,        // requests accepted since reset
    output reg  [63:0] row_hits,
    output reg  [63:0] row_misses,
    output reg  [63:0] row_empties,
    output reg  [63:0] bus_ps,
    output reg  [63:0] refresh_waits
);

localparam QD = 512;             // requests in flight (wr_idx and rd_idx are 9 bits)
localparam MAX_CH = 8, MAX_BANKS = 16, MAX_B = MAX_CH * MAX_BANKS;
localparam [63:0] LB = LINE_BYTES;

// ---------------------------------------------------------------- run settings
reg [63:0] model, ch_log2, banks_log2, row_lines_log2, unit_ps, tck_ps, rl, burst_ps;
reg [63:0] trcd_ps, trp_ps, tras_ps, trrd_ps, tfaw_ps, trtp_ps, trefi_ps, trfc_ps, ctrl_ps;

function [63:0] arg;             // +dram_<name>=<int>, 0 when absent
    input [8*32-1:0] fmt;
    reg   [31:0] v;
    begin
        if (!$value$plusargs(fmt, v)) v = 0;
        arg = {32'd0, v};
    end
endfunction

initial begin
    model          = arg("dram_model=%d");
    ch_log2        = arg("dram_ch_log2=%d");
    banks_log2     = arg("dram_banks_log2=%d");
    row_lines_log2 = arg("dram_row_lines_log2=%d");
    unit_ps        = arg("dram_unit_ps=%d");
    tck_ps         = arg("dram_tck_ps=%d");
    rl             = arg("dram_rl=%d");
    burst_ps       = arg("dram_burst_ps=%d");
    trcd_ps        = arg("dram_trcd_ps=%d");
    trp_ps         = arg("dram_trp_ps=%d");
    tras_ps        = arg("dram_tras_ps=%d");
    trrd_ps        = arg("dram_trrd_ps=%d");
    tfaw_ps        = arg("dram_tfaw_ps=%d");
    trtp_ps        = arg("dram_trtp_ps=%d");
    trefi_ps       = arg("dram_trefi_ps=%d");
    trfc_ps        = arg("dram_trfc_ps=%d");
    ctrl_ps        = arg("dram_ctrl_ps=%d");
    if (model == 1 && (ch_log2 > 3 || banks_log2 > 4 || unit_ps == 0 || tck_ps == 0)) begin
        $display("tb_dram: bad lpddr settings (channels 2^%0d, banks 2^%0d, unit %0d ps, tCK %0d ps)",
                 ch_log2, banks_log2, unit_ps, tck_ps);
        $finish;
    end
end

// ---------------------------------------------------------------- the queue
reg [63:0] q_ready [0:QD-1];     // the cycle each request's data is ready
reg [9:0]  q_wr, q_rd;
wire [9:0] q_used = q_wr - q_rd;
assign full       = q_used >= QD;
assign head_ready = (q_used != 0) && (cycle >= q_ready[q_rd[8:0]]);
assign wr_idx     = q_wr[8:0];
assign rd_idx     = q_rd[8:0];
reg [63:0] last_ready;

// the fixed model's state
reg [63:0] bus_free;
wire [31:0] jitter = (jit == 32'd0) ? 32'd0 : rnd % (jit + 32'd1);

// the lpddr model's state: per bank (channel * banks + bank) and per channel
reg        b_open  [0:MAX_B-1];
reg [31:0] b_row   [0:MAX_B-1];
reg [63:0] b_act   [0:MAX_B-1];  // its row's ACT
reg [63:0] b_cas   [0:MAX_B-1];  // the earliest next READ (row hit)
reg [63:0] b_pre   [0:MAX_B-1];  // the earliest PRE
reg [63:0] b_ref   [0:MAX_B-1];  // the refresh interval of its last READ
reg [63:0] c_bus   [0:MAX_CH-1]; // data bus free from
reg [63:0] c_faw0  [0:MAX_CH-1]; // the channel's last four ACTs, oldest first
reg [63:0] c_faw1  [0:MAX_CH-1];
reg [63:0] c_faw2  [0:MAX_CH-1];
reg [63:0] c_faw3  [0:MAX_CH-1];
reg [2:0]  c_acts  [0:MAX_CH-1]; // ACTs so far, up to 4
integer i;

reg [63:0] slot_t, ready_t, t, k, line, rest, ch, b, row;
reg [2:0]  ci;                   // ch and b as indices
reg [6:0]  bi;

// plan: this request's counter (0 hit, 1 miss, 2 empty), ACT (p_has_act), READ and
// data from t_in on, the bank open or not; it changes no state
reg [1:0]  p_kind;
reg        p_has_act;
reg [63:0] p_act, p_cas, p_data;
task plan;
    input [63:0] t_in;
    input        open_in;
    begin
        if (open_in && {32'd0, b_row[bi]} == row) begin
            p_kind    = 2'd0;
            p_has_act = 1'b0;
            p_act     = 64'd0;
            p_cas     = (t_in > b_cas[bi]) ? t_in : b_cas[bi];
        end else begin
            p_kind    = open_in ? 2'd1 : 2'd2;
            p_has_act = 1'b1;
            p_act     = open_in ? ((t_in > b_pre[bi]) ? t_in : b_pre[bi]) + trp_ps : t_in;
            if (c_acts[ci] != 3'd0 && p_act < c_faw3[ci] + trrd_ps) p_act = c_faw3[ci] + trrd_ps;
            if (c_acts[ci] == 3'd4 && p_act < c_faw0[ci] + tfaw_ps) p_act = c_faw0[ci] + tfaw_ps;
            p_cas = p_act + trcd_ps;
        end
        p_data = p_cas + rl * tck_ps;
        if (p_data < c_bus[ci]) p_data = c_bus[ci];
        p_cas = p_data - rl * tck_ps;                 // the READ as the data bus lets it issue
    end
endtask

reg        in_win;

always @(posedge clk) begin
    if (req_fire) begin
        if (model == 1) begin
            line = {32'd0, req_addr} / LB;
            ch   = line & ((64'd1 << ch_log2) - 64'd1);
            rest = line >> ch_log2;
            b    = ch * MAX_BANKS + ((rest >> row_lines_log2) & ((64'd1 << banks_log2) - 64'd1));
            row  = rest >> (row_lines_log2 + banks_log2);
            ci   = ch[2:0];
            bi   = b[6:0];
            t = (cycle * unit_ps + tck_ps - 1) / tck_ps * tck_ps;
            plan(t, b_open[bi]);
            if (trefi_ps != 0) begin
                k = p_cas / trefi_ps;
                in_win = k != 0 && p_cas - k * trefi_ps < trfc_ps;
                if (k > b_ref[bi] && (b_open[bi] || in_win)) begin
                    // a refresh since the bank's last READ closed its row, or this
                    // READ falls in one: an ACT after the refresh's end
                    plan(((t > (in_win ? k : b_ref[bi] + 1) * trefi_ps + trfc_ps) ? t
                          : (in_win ? k : b_ref[bi] + 1) * trefi_ps + trfc_ps), 1'b0);
                    refresh_waits <= refresh_waits + 1;
                end
                b_ref[bi] = p_cas / trefi_ps;
            end
            case (p_kind)
                2'd0:    row_hits    <= row_hits + 1;
                2'd1:    row_misses  <= row_misses + 1;
                default: row_empties <= row_empties + 1;
            endcase
            if (p_has_act) begin
                c_faw0[ci] = c_faw1[ci];
                c_faw1[ci] = c_faw2[ci];
                c_faw2[ci] = c_faw3[ci];
                c_faw3[ci] = p_act;
                if (c_acts[ci] != 3'd4) c_acts[ci] = c_acts[ci] + 3'd1;
                b_open[bi] = 1'b1;
                b_row[bi]  = row[31:0];
                b_act[bi]  = p_act;
            end
            c_bus[ci] = p_data + burst_ps;
            b_cas[bi] = p_cas + burst_ps;
            b_pre[bi] = b_act[bi] + tras_ps;
            if (b_pre[bi] < p_cas + trtp_ps) b_pre[bi] = p_cas + trtp_ps;
            bus_ps  <= bus_ps + burst_ps;
            ready_t = (p_data + burst_ps + ctrl_ps + unit_ps - 1) / unit_ps;
        end else begin
            slot_t  = (bus_free > cycle) ? bus_free : cycle;
            ready_t = slot_t + lat_cpl + lat + {32'd0, jitter};
            bus_free <= slot_t + lat_cpl;
        end
        if (ready_t < last_ready) ready_t = last_ready;  // responses in request order
        q_ready[q_wr[8:0]] <= ready_t;
        q_wr       <= q_wr + 1;
        last_ready <= ready_t;
        lines      <= lines + 1;
    end
    if (rsp_fire)
        q_rd <= q_rd + 1;
    if (rst) begin
        q_wr          <= 0;
        q_rd          <= 0;
        bus_free      <= 0;
        last_ready    <= 0;
        lines         <= 0;
        row_hits      <= 0;
        row_misses    <= 0;
        row_empties   <= 0;
        bus_ps        <= 0;
        refresh_waits <= 0;
        for (i = 0; i < MAX_B; i = i + 1) begin
            b_open[i] = 1'b0;
            b_row[i]  = 0;
            b_act[i]  = 0;
            b_cas[i]  = 0;
            b_pre[i]  = 0;
            b_ref[i]  = 0;
        end
        for (i = 0; i < MAX_CH; i = i + 1) begin
            c_bus[i]  = 0;
            c_acts[i] = 0;
            c_faw0[i] = 0;
            c_faw1[i] = 0;
            c_faw2[i] = 0;
            c_faw3[i] = 0;
        end
    end
end

endmodule

`resetall
