// SPDX-License-Identifier: MIT
`resetall
`timescale 1ns / 1ps
`default_nettype none

// The DRAM models' own bench (tb/dram/): a request source in front of tb_dram
// that reads its requests from +reqs=<file> (per request two big-endian words:
// the byte address, then 1 to wait until every earlier response is back, for
// the idle latencies, or 0), offers one a cycle while the queue has room, and
// takes every response at once.  It logs each request's accept cycle to +acc
// and each response's cycle to +rsp (64-bit little-endian words, in order);
// the host checks them against tb/tni/dram.py's model and measures from them.
// Python only starts the run and waits for `done`.
module tb_dram_bench #(
    parameter MAX_REQS = 1 << 20
) (
    input  wire        clk,
    input  wire        rst_in,
    input  wire        start_in,
    input  wire [31:0] n_reqs_in,
    input  wire [31:0] dram_lat_in,
    input  wire [31:0] dram_cpl_in,
    output reg         done,
    output reg  [63:0] cycle,
    output wire [63:0] dram_lines,
    output wire [63:0] dram_row_hits,
    output wire [63:0] dram_row_misses,
    output wire [63:0] dram_row_empties,
    output wire [63:0] dram_bus_ps,
    output wire [63:0] dram_refresh_waits
);

reg        rst, start;
reg [31:0] n_reqs, dram_lat, dram_cpl;
always @(posedge clk) begin
    rst      <= rst_in;
    start    <= start_in;
    n_reqs   <= n_reqs_in;
    dram_lat <= dram_lat_in;
    dram_cpl <= dram_cpl_in;
end

reg [31:0] reqs [0:2*MAX_REQS-1];
integer fd_in, n_read, fd_acc, fd_rsp;
reg [8*512-1:0] path;
initial begin
    if ($value$plusargs("reqs=%s", path)) begin
        fd_in = $fopen(path, "rb");
        n_read = $fread(reqs, fd_in);
        $fclose(fd_in);
    end
    fd_acc = 0;
    fd_rsp = 0;
    if ($value$plusargs("acc=%s", path)) fd_acc = $fopen(path, "wb");
    if ($value$plusargs("rsp=%s", path)) fd_rsp = $fopen(path, "wb");
end

reg  [31:0] next, answered;
reg         running;
wire        full, head;
wire [8:0]  wr_idx, rd_idx;
wire        wait_all = reqs[2*next + 1][0];
wire        req_fire = running && next < n_reqs && !full && !(wait_all && answered != next);
wire        rsp_fire = head;

tb_dram u_dram (
    .clk(clk), .rst(rst), .cycle(cycle), .req_fire(req_fire), .req_addr(reqs[2*next]),
    .rsp_fire(rsp_fire), .lat(dram_lat), .lat_cpl(dram_cpl), .jit(32'd0), .rnd(32'd0),
    .full(full), .head_ready(head), .wr_idx(wr_idx), .rd_idx(rd_idx),
    .lines(dram_lines), .row_hits(dram_row_hits), .row_misses(dram_row_misses),
    .row_empties(dram_row_empties), .bus_ps(dram_bus_ps), .refresh_waits(dram_refresh_waits));

always @(posedge clk) begin
    cycle <= cycle + 1;
    if (start && !running && !done) running <= 1'b1;
    if (req_fire) begin
        if (fd_acc != 0) $fwrite(fd_acc, "%u", cycle);
        next <= next + 1;
    end
    if (rsp_fire) begin
        if (fd_rsp != 0) $fwrite(fd_rsp, "%u", cycle);
        answered <= answered + 1;
        if (answered + 1 == n_reqs) begin
            done    <= 1'b1;
            running <= 1'b0;
            if (fd_acc != 0) $fflush(fd_acc);
            if (fd_rsp != 0) $fflush(fd_rsp);
        end
    end
    if (rst) begin
        cycle    <= 0;
        next     <= 0;
        answered <= 0;
        running  <= 1'b0;
        done     <= 1'b0;
    end
end

endmodule

`resetall
