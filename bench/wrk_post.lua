-- wrk script of bench/bench_throughput.py: POST the JSON bodies of a file in turn, print a summary.
--
-- wrk -s bench/wrk_post.lua URL -- BODIES_FILE HEADER...
--   BODIES_FILE  one JSON body per line
--   HEADER       "Name: value" pairs sent with every request
-- Each connection starts at its own offset into the bodies, so that all of them are sent even
-- at few requests per connection. The last line printed is a JSON object (latencies in
-- microseconds) that the benchmark reads.

local bodies = {}
local headers = {["Content-Type"] = "application/json"}
local counter = 0

function init(args)
  local fh = assert(io.open(args[1], "r"))
  for line in fh:lines() do
    if #line > 0 then
      bodies[#bodies + 1] = line
    end
  end
  fh:close()
  for i = 2, #args do
    local name, value = args[i]:match("^([^:]+):%s*(.*)$")
    headers[name] = value
  end
  counter = math.random(#bodies)
end

function request()
  counter = counter % #bodies + 1
  return wrk.format("POST", nil, headers, bodies[counter])
end

function done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    '{"requests": %d, "duration_us": %d, "connect": %d, "read": %d, "write": %d, "status": %d, "timeout": %d, '
      .. '"p50_us": %d, "p99_us": %d, "max_us": %d, "mean_us": %.1f}\n',
    summary.requests, summary.duration, e.connect, e.read, e.write, e.status, e.timeout,
    latency:percentile(50), latency:percentile(99), latency.max, latency.mean))
end
