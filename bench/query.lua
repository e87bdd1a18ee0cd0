-- wrk script for bench/query: every request is one POST /v1/xml from a random clinic
-- (its own key), mixing the queries a clinic makes: its exam list page by page (60%),
-- one exam by code (20%), a patient name search (20%). Keys come from keys.txt.
local keys = {}
local clinics = 0

function init(args)
  for line in io.lines(args[1]) do
    clinics = clinics + 1
    keys[clinics] = line
  end
  math.randomseed(os.time() + math.floor(os.clock() * 100000))
end

local function body(clinic)
  local r = math.random(100)
  local q
  if r <= 60 then
    q = string.format('<query-exams offset="%d" limit="20"/>', 20 * math.random(0, 9))
  elseif r <= 80 then
    q = string.format('<query-exams code="E%05d"/>', clinic - 1 + clinics * math.random(0, 199))
  else
    q = string.format('<query-exams patient-name="%04d"/>', math.random(0, 999))
  end
  return '<divitor-request version="1">' .. q .. '</divitor-request>'
end

function request()
  local clinic = math.random(clinics)
  return wrk.format("POST", "/v1/xml",
    {["Authorization"] = "Bearer " .. keys[clinic], ["Content-Type"] = "application/xml"}, body(clinic))
end

local errors = 0
function response(status, headers, body)
  if status ~= 200 then errors = errors + 1 end
end

function done(summary, latency, requests)
  io.write(string.format("p50_ms=%.3f p90_ms=%.3f p99_ms=%.3f max_ms=%.3f requests=%d rps=%.1f non2xx=%d\n",
    latency:percentile(50) / 1000, latency:percentile(90) / 1000, latency:percentile(99) / 1000,
    latency.max / 1000, summary.requests, summary.requests / (summary.duration / 1e6),
    summary.errors.status))
end
