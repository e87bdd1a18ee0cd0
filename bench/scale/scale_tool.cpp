// divitor-scale: what bench/scale needs beyond the product's own binaries.
//
//   divitor-scale fill-sqlite INDEX --exams N [--series-per-exam 2] [--instances-per-series 5]
//                 [--clinics K] [--clinic-prefix P] [--tag T] [--seed S] [--instance-path PATH]
//       Creates (or migrates) the SQLite index with SqliteIndex, then adds N exams by direct
//       inserts through the index's own tables, in one transaction: per exam a patient, a
//       study, its series and instances (complete, attached to the exam), one finished
//       render job and one published version, the exam finished, in clinic P000..P(K-1).
//       UIDs carry a random part (as scanners' do), so new UIDs land all over the unique
//       indexes. --instance-path: every instance row names this file (relative to the archive
//       root) instead of its own: divitor-scp's start-up recovery drops rows whose file is
//       missing, and 10^6 real files are not what is measured. Prints what it added and how
//       long it took.
//
//   divitor-scale sqlite-arrivals INDEX [--count 3000] [--per-series 300]
//       What the durable store asks of the index per new instance, timed (see below).
//
//   divitor-scale sqlite-queries INDEX [--rounds 2000] [--clinics 10]
//       The query endpoint's index work for bench/scale/run's mix, CPU time per query.
//
//   divitor-scale pg-claims CONNECTION --jobs N [--hosts 3] [--workers 8]
//       N pending jobs (one per exam, added by direct inserts), then WORKERS threads spread
//       over HOSTS processes, each thread on its own PgIndex connection, claim and finish
//       jobs through PgIndex until none is left. Prints claims/s and the claim latency, and
//       checks that every job was claimed and finished exactly once.
//
//   divitor-scale pg-notify CONNECTION --samples N
//       A host process waits on PgJobSignal (LISTEN divitor_jobs) and claims through PgIndex
//       as divitor-renderd does; this process adds N jobs through PgIndex at random
//       intervals. Prints the delay from each job's creation to its claim by the host.
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/archive/job_signal.h"
#include "core/archive/pg_connection.h"
#include "core/archive/pg_index.h"
#include "core/archive/sqlite_connection.h"
#include "core/archive/sqlite_index.h"
#include "core/error/error.h"

namespace {

using namespace divitor::archive;
using Clock = std::chrono::steady_clock;

[[noreturn]] void usage(const std::string& what) {
  throw std::runtime_error("divitor-scale: " + what + " (see the comment at the top of bench/scale/scale_tool.cpp)");
}

// --name value options after the positional argument.
std::map<std::string, std::string> options(int argc, char** argv, int first) {
  std::map<std::string, std::string> out;
  for (int i = first; i < argc; i += 2) {
    const std::string name = argv[i];
    if (name.rfind("--", 0) != 0 || i + 1 >= argc) usage("expected --option value at '" + name + "'");
    out[name.substr(2)] = argv[i + 1];
  }
  return out;
}

long option(const std::map<std::string, std::string>& o, const std::string& name, long fallback) {
  const auto it = o.find(name);
  if (it == o.end()) return fallback;
  try {
    std::size_t used = 0;
    const long v = std::stol(it->second, &used);
    if (used != it->second.size() || v < 0) throw std::invalid_argument(name);
    return v;
  } catch (const std::exception&) {
    usage("--" + name + " wants a non-negative integer, not '" + it->second + "'");
  }
}

std::string textOption(const std::map<std::string, std::string>& o, const std::string& name, const std::string& fallback) {
  const auto it = o.find(name);
  return it == o.end() ? fallback : it->second;
}

std::string padded(long value, int width) {
  std::string s = std::to_string(value);
  return std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(s.size()))), '0') + s;
}

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(rank, v.size() - 1)];
}

// ------------------------------------------------------------------ fill-sqlite

int fillSqlite(const std::filesystem::path& path, const std::map<std::string, std::string>& o) {
  const long exams = option(o, "exams", 0);
  const long seriesPerExam = option(o, "series-per-exam", 2);
  const long instancesPerSeries = option(o, "instances-per-series", 5);
  const long clinics = std::max(1L, option(o, "clinics", 200));
  const std::string prefix = textOption(o, "clinic-prefix", "clinic");
  const std::string tag = textOption(o, "tag", "F");
  const std::string instancePath = textOption(o, "instance-path", "");
  std::mt19937_64 random(static_cast<std::uint64_t>(option(o, "seed", 22)));
  if (exams < 1) usage("fill-sqlite needs --exams N (N >= 1)");
  if (seriesPerExam < 1 || seriesPerExam > 2) usage("--series-per-exam is 1 or 2");

  { SqliteIndex create(path); }  // the product's schema, at this build's version
  SqliteConnection db(path, 10000);
  db.execute("PRAGMA foreign_keys = ON");
  const auto t0 = Clock::now();
  const Timestamp base = 1735689600000;  // 2025-01-01
  long instances = 0;
  db.execute("BEGIN IMMEDIATE");
  for (long i = 0; i < exams; ++i) {
    const std::string n = padded(i, 7);
    const std::string patientId = tag + "P" + n;
    const std::string name = "Fill^" + tag + n;
    const std::string studyUid = "1.2.826.0.1.3680043.10.22." + std::to_string(random() % 900000000 + 100000000) + "." +
                                 std::to_string(i);
    const std::string date = "202" + std::to_string(4 + i % 2) + padded(1 + i / 2 % 12, 2) + padded(1 + i / 24 % 28, 2);
    const std::string accession = i % 4 == 3 ? "" : tag + "A" + n;
    const std::string code = tag + n;
    const std::string clinic = prefix + padded(i % clinics, 3);
    const Timestamp at = base + i * 60000;

    db.prepare("INSERT INTO patients (patient_id, name, birth_date, sex) VALUES (?, ?, '19800101', ?)")
        .bind(1, patientId)
        .bind(2, name)
        .bind(3, i % 2 ? "F" : "M")
        .run();
    const RowId patient = db.lastInsertRowId();
    db.prepare(
          "INSERT INTO studies (patient_id, study_uid, date, time, accession, description) "
          "VALUES (?, ?, ?, '101010', ?, 'Plaster')")
        .bind(1, patient)
        .bind(2, studyUid)
        .bind(3, date)
        .bind(4, accession)
        .run();
    const RowId study = db.lastInsertRowId();
    db.prepare(
          "INSERT INTO exams (code, accession, patient_id, patient_name, study_date, study_uid, state, clinic, "
          "created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, 'finished', ?, ?, ?)")
        .bind(1, code)
        .bind(2, accession)
        .bind(3, patientId)
        .bind(4, name)
        .bind(5, date)
        .bind(6, studyUid)
        .bind(7, clinic)
        .bind(8, at)
        .bind(9, at)
        .run();
    const RowId exam = db.lastInsertRowId();
    for (long s = 0; s < seriesPerExam; ++s) {
      const std::string seriesUid = studyUid + "." + std::to_string(s + 1);
      const std::string dir = "dicom/" + studyUid + "/" + seriesUid;
      db.prepare(
            "INSERT INTO series (study_id, exam_id, series_uid, modality, description, number, state, arch, directory, "
            "header_path, instance_count, first_arrival, last_arrival) "
            "VALUES (?, ?, ?, 'CT', ?, ?, 'complete', ?, ?, ?, ?, ?, ?)")
          .bind(1, study)
          .bind(2, exam)
          .bind(3, seriesUid)
          .bind(4, s == 0 ? "Maxilla" : "Mandible")
          .bind(5, s + 1)
          .bind(6, s == 0 ? "maxillary" : "mandible")
          .bind(7, dir)
          .bind(8, dir + "/series.xml")
          .bind(9, instancesPerSeries)
          .bind(10, at)
          .bind(11, at + 30000)
          .run();
      const RowId series = db.lastInsertRowId();
      for (long k = 0; k < instancesPerSeries; ++k) {
        const std::string sop = seriesUid + "." + std::to_string(k + 1);
        char fingerprint[48];
        std::snprintf(fingerprint, sizeof fingerprint, "xxh3-128:%016llx%016llx",
                      static_cast<unsigned long long>(random()), static_cast<unsigned long long>(random()));
        db.prepare(
              "INSERT INTO instances (series_id, sop_uid, sop_class, transfer_syntax, path, size, fingerprint, "
              "calling_ae, received_at) VALUES (?, ?, '1.2.840.10008.5.1.4.1.1.2', '1.2.840.10008.1.2.1', ?, 131072, "
              "?, 'CT01', ?)")
            .bind(1, series)
            .bind(2, sop)
            .bind(3, instancePath.empty() ? dir + "/" + sop + ".dcm" : instancePath)
            .bind(4, fingerprint)
            .bind(5, at + k * 100)
            .run();
        ++instances;
      }
    }
    db.prepare(
          "INSERT INTO render_jobs (exam_id, batch_path, state, attempts, created_at, updated_at, started_at, "
          "finished_at, render_key) VALUES (?, ?, 'finished', 1, ?, ?, ?, ?, ?)")
        .bind(1, exam)
        .bind(2, "spool/done/" + code + ".render.xml")
        .bind(3, at + 40000)
        .bind(4, at + 90000)
        .bind(5, at + 50000)
        .bind(6, at + 90000)
        .bind(7, "tracker:" + std::to_string(random()))
        .run();
    const RowId job = db.lastInsertRowId();
    db.prepare("INSERT INTO exam_versions (exam_id, version, job_id, published_at) VALUES (?, 1, ?, ?)")
        .bind(1, exam)
        .bind(2, job)
        .bind(3, at + 90000)
        .run();
  }
  db.execute("COMMIT");
  std::cout << "fill-sqlite: " << exams << " exams, " << exams * seriesPerExam << " series, " << instances
            << " instances (clinics " << prefix << "000.." << prefix << padded(clinics - 1, 3) << ") added to "
            << path.string() << " in " << secondsSince(t0) << " s\n";
  return 0;
}

// ------------------------------------------------------------------ sqlite-arrivals

// What the durable store asks of the index per new instance (findInstance twice, then
// recordArrival), timed per instance: the index's share of an ingest, without the network
// and the disk's fsync around it. Series of --per-series instances, as a scanner sends.
int sqliteArrivals(const std::filesystem::path& path, const std::map<std::string, std::string>& o) {
  const long count = std::max(1L, option(o, "count", 3000));
  const long perSeries = std::max(1L, option(o, "per-series", 300));
  std::mt19937_64 random(static_cast<std::uint64_t>(option(o, "seed", 7)));
  SqliteIndex index(path);
  const std::string root = "1.2.826.0.1.3680043.10.23." + std::to_string(random() % 900000000 + 100000000);
  std::vector<double> times;
  const auto t0 = Clock::now();
  for (long i = 0; i < count; ++i) {
    const long series = i / perSeries;
    InstanceArrival a;
    a.patientId = "ARR" + padded(series, 5);
    a.patientName = "Arrival^" + padded(series, 5);
    a.patientBirthDate = "19800101";
    a.patientSex = "F";
    a.studyUid = root + "." + std::to_string(series);
    a.studyDate = "20261222";
    a.studyTime = "101010";
    a.accessionNumber = "ARR" + padded(series, 5);
    a.studyDescription = "Plaster";
    a.seriesUid = a.studyUid + ".1";
    a.modality = "CT";
    a.seriesDescription = "Maxilla";
    a.seriesNumber = 1;
    a.seriesDirectory = "dicom/" + a.studyUid + "/" + a.seriesUid;
    a.sopInstanceUid = a.seriesUid + "." + std::to_string(i % perSeries + 1);
    a.sopClassUid = "1.2.840.10008.5.1.4.1.1.2";
    a.transferSyntaxUid = "1.2.840.10008.1.2.1";
    a.path = a.seriesDirectory + "/" + a.sopInstanceUid + ".dcm";
    a.size = 131072;
    a.fingerprint = "xxh3-128:" + std::string(32, 'a');
    a.callingAe = "CT01";
    a.receivedAt = systemNow();
    const auto c0 = Clock::now();
    if (index.findInstance(a.sopInstanceUid) || index.findInstance(a.sopInstanceUid))
      throw std::runtime_error("instance " + a.sopInstanceUid + " is already indexed");
    index.recordArrival(a, DuplicateAction::Replace);
    times.push_back(secondsSince(c0));
  }
  const double total = secondsSince(t0);
  std::printf("sqlite-arrivals: %ld instances into %s: %.0f inst/s; per instance median %.3f ms, p99 %.3f ms, "
              "worst %.3f ms\n",
              count, path.c_str(), static_cast<double>(count) / total, percentile(times, 50) * 1e3,
              percentile(times, 99) * 1e3, *std::max_element(times.begin(), times.end()) * 1e3);
  return 0;
}

// ------------------------------------------------------------------ sqlite-queries

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
}

// The query endpoint's work in the index for the wrk mix of bench/scale/run (a clinic key's
// look-up, then its list pages, codes, patient IDs, names, states, date ranges, manifests)
// on the probe clinics of fill-sqlite --clinic-prefix probe --tag Q, without HTTP: per
// kind, the median and p99 of the thread's CPU time (what the machine's load cannot
// stretch) and the wall median.
int sqliteQueries(const std::filesystem::path& path, const std::map<std::string, std::string>& o) {
  const long rounds = std::max(1L, option(o, "rounds", 2000));
  const long clinics = std::max(1L, option(o, "clinics", 10));
  std::mt19937 random(5);
  SqliteIndex index(path);
  const char* kinds[] = {"list page", "code", "patient id", "patient name", "state", "date range", "manifest"};
  std::map<std::string, std::vector<double>> cpu, wall;
  for (long r = 0; r < rounds; ++r) {
    for (const char* kind : kinds) {
      const long clinic = static_cast<long>(random() % clinics);
      const std::string exam = padded(clinic + clinics * static_cast<long>(random() % 100), 7);
      const double c0 = threadCpuSeconds();
      const auto w0 = Clock::now();
      index.findClinicByKeyHash(std::string(64, 'a'));
      ExamQuery q;
      q.clinic = "probe" + padded(clinic, 3);
      q.limit = 20;
      const std::string k = kind;
      if (k == "list page") q.offset = 20 * static_cast<int>(random() % 5);
      if (k == "code") q.code = "Q" + exam;
      if (k == "patient id") q.patientId = "QP" + exam;
      if (k == "patient name") q.patientName = "q" + exam;
      if (k == "state") q.state = ExamState::Finished;
      if (k == "date range") {
        q.dateFrom = "20240101";
        q.dateTo = "20240630";
      }
      if (k == "manifest") {
        if (!index.findExam("Q" + exam)) throw std::runtime_error("no exam Q" + exam + " in " + path.string());
        index.listExamSeries("Q" + exam);
      } else if (index.queryExams(q).total == 0 && k != "date range") {
        throw std::runtime_error(k + " of clinic " + *q.clinic + " found nothing in " + path.string());
      }
      cpu[k].push_back(threadCpuSeconds() - c0);
      wall[k].push_back(secondsSince(w0));
    }
  }
  std::vector<double> all;
  for (const char* kind : kinds) {
    const auto& c = cpu[kind];
    all.insert(all.end(), c.begin(), c.end());
    std::printf("sqlite-queries %-12s CPU median %.3f ms p99 %.3f ms, wall median %.3f ms\n", kind,
                percentile(c, 50) * 1e3, percentile(c, 99) * 1e3, percentile(wall[kind], 50) * 1e3);
  }
  std::printf("sqlite-queries all: CPU median %.3f ms, p99 %.3f ms (%ld rounds of %zu kinds)\n", percentile(all, 50) * 1e3,
              percentile(all, 99) * 1e3, rounds, std::size(kinds));
  return 0;
}

// ------------------------------------------------------------------ PostgreSQL

// N exams without jobs, by direct inserts (codes TAG0000000..): the jobs' exams.
std::vector<std::string> addPgExams(const PgSettings& settings, long count, const std::string& tag) {
  { PgIndex create(settings); }  // the product's schema
  PgConnection db(settings);
  db.exec(
      "INSERT INTO exams (code, state, clinic, created_at, updated_at) "
      "SELECT $1 || lpad(i::text, 7, '0'), 'receiving', 'bench', 0, 0 FROM generate_series(0, $2 - 1) AS i",
      params(tag, static_cast<std::int64_t>(count)));
  std::vector<std::string> codes;
  for (long i = 0; i < count; ++i) codes.push_back(tag + padded(i, 7));
  return codes;
}

// Every job finished once, one published version each: nothing claimed twice or lost.
void checkJobsDoneOnce(const PgSettings& settings, long expected) {
  PgConnection db(settings);
  PgResult r = db.exec(
      "SELECT (SELECT count(*) FROM render_jobs WHERE state = 'finished' AND attempts = 1), "
      "(SELECT count(*) FROM render_jobs WHERE state <> 'finished'), (SELECT count(*) FROM exam_versions)");
  if (r.int64(0, 0) != expected || r.int64(0, 1) != 0 || r.int64(0, 2) != expected)
    throw std::runtime_error("jobs not done exactly once: " + std::to_string(r.int64(0, 0)) + " finished at attempt 1, " +
                             std::to_string(r.int64(0, 1)) + " not finished, " + std::to_string(r.int64(0, 2)) +
                             " versions; expected " + std::to_string(expected));
}

void writeAll(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("divitor-scale: write to the parent's pipe failed");
    done += static_cast<std::size_t>(n);
  }
}

std::string readAll(int fd) {
  std::string out;
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return out;
    out.append(buf, static_cast<std::size_t>(n));
  }
}

void readByte(int fd) {
  char c = 0;
  while (::read(fd, &c, 1) < 0 && errno == EINTR) {
  }
}

int waitChildren(const std::vector<pid_t>& children) {
  int failed = 0;
  for (const pid_t pid : children) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  return failed;
}

int pgClaims(const std::string& connection, const std::map<std::string, std::string>& o) {
  const long jobs = option(o, "jobs", 2000);
  const int hosts = static_cast<int>(std::max(1L, option(o, "hosts", 3)));
  const int workers = static_cast<int>(std::max(1L, option(o, "workers", 8)));
  const PgSettings settings{connection, {}};
  const auto codes = addPgExams(settings, jobs, "J");
  {
    PgConnection db(settings);
    db.exec(
        "INSERT INTO render_jobs (exam_id, batch_path, state, created_at, updated_at) "
        "SELECT id, 'spool/pending/' || code || '.render.xml', 'pending', 0, 0 FROM exams WHERE code LIKE 'J%' ORDER BY id");
    db.execute("ANALYZE");
  }
  int ready[2], go[2], results[2];
  if (::pipe(ready) != 0 || ::pipe(go) != 0 || ::pipe(results) != 0) throw std::runtime_error("pipe failed");
  std::vector<pid_t> children;
  for (int h = 0; h < hosts; ++h) {
    const int threads = workers / hosts + (h < workers % hosts ? 1 : 0);
    if (threads == 0) continue;
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid > 0) {
      children.push_back(pid);
      continue;
    }
    // A render host: its workers, each on its own connection.
    try {
      const std::string owner = "scale-host-" + std::to_string(h) + ":" + std::to_string(::getpid());
      std::vector<std::unique_ptr<PgIndex>> indexes;
      for (int t = 0; t < threads; ++t) indexes.push_back(std::make_unique<PgIndex>(settings));
      writeAll(ready[1], "r");
      readByte(go[0]);
      std::vector<std::vector<double>> latencies(static_cast<std::size_t>(threads));
      std::vector<std::int64_t> lastEnd(static_cast<std::size_t>(threads), 0);
      std::atomic<bool> failed{false};
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&, t] {
          try {
            PgIndex& index = *indexes[static_cast<std::size_t>(t)];
            while (true) {
              const auto c0 = Clock::now();
              const auto job = index.claimRenderJob(owner, systemNow(), std::chrono::minutes(5));
              latencies[static_cast<std::size_t>(t)].push_back(secondsSince(c0));
              if (!job) break;
              if (!index.finishRenderJob(job->id, owner, systemNow()))
                throw std::runtime_error("job " + std::to_string(job->id) + " lost its lease");
              lastEnd[static_cast<std::size_t>(t)] = wallMicros();
            }
          } catch (const std::exception& e) {
            std::cerr << "pg-claims worker: " << e.what() << "\n";
            failed = true;
          }
        });
      }
      for (auto& th : pool) th.join();
      std::string out;
      for (int t = 0; t < threads; ++t) {
        const auto& l = latencies[static_cast<std::size_t>(t)];
        out += "W " + std::to_string(l.size() - 1) + " " + std::to_string(lastEnd[static_cast<std::size_t>(t)]);
        for (std::size_t k = 0; k + 1 < l.size(); ++k) out += " " + std::to_string(l[k]);
        out += "\n";
      }
      writeAll(results[1], out);
      std::_Exit(failed ? 1 : 0);
    } catch (const std::exception& e) {
      std::cerr << "pg-claims host " << h << ": " << e.what() << "\n";
      std::_Exit(1);
    }
  }
  ::close(ready[1]);
  ::close(results[1]);
  for (std::size_t i = 0; i < children.size(); ++i) readByte(ready[0]);
  const std::int64_t start = wallMicros();
  writeAll(go[1], std::string(children.size(), 'g'));
  const std::string report = readAll(results[0]);
  if (waitChildren(children) != 0) throw std::runtime_error("a pg-claims host failed (its message is above)");
  long claimed = 0;
  std::int64_t end = start;
  std::vector<double> latencies;
  std::size_t pos = 0;
  while (pos < report.size()) {
    const std::size_t eol = report.find('\n', pos);
    const std::string line = report.substr(pos, eol - pos);
    pos = eol == std::string::npos ? report.size() : eol + 1;
    if (line.rfind("W ", 0) != 0) continue;
    std::vector<std::string> f;
    std::size_t p = 2;
    while (p < line.size()) {
      const std::size_t sp = line.find(' ', p);
      f.push_back(line.substr(p, sp - p));
      p = sp == std::string::npos ? line.size() : sp + 1;
    }
    claimed += std::stol(f[0]);
    end = std::max<std::int64_t>(end, std::stoll(f[1]));
    for (std::size_t k = 2; k < f.size(); ++k) latencies.push_back(std::stod(f[k]));
  }
  if (claimed != jobs) throw std::runtime_error("claimed " + std::to_string(claimed) + " of " + std::to_string(jobs) + " jobs");
  checkJobsDoneOnce(settings, jobs);
  const double seconds = static_cast<double>(end - start) / 1e6;
  std::printf("pg-claims: %ld jobs, %d workers on %zu hosts (a connection each): %.2f s, %.0f claims/s (claim + finish); "
              "claim latency median %.2f ms, p99 %.2f ms; every job finished once\n",
              jobs, workers, children.size(), seconds, static_cast<double>(jobs) / seconds,
              percentile(latencies, 50) * 1e3, percentile(latencies, 99) * 1e3);
  return 0;
}

int pgNotify(const std::string& connection, const std::map<std::string, std::string>& o) {
  const long samples = std::max(1L, option(o, "samples", 100));
  const PgSettings settings{connection, {}};
  const auto codes = addPgExams(settings, samples, "N");
  int ready[2], results[2];
  if (::pipe(ready) != 0 || ::pipe(results) != 0) throw std::runtime_error("pipe failed");
  const pid_t host = ::fork();
  if (host < 0) throw std::runtime_error("fork failed");
  if (host == 0) {
    // divitor-renderd's idle loop: claim while there is a job, else wait on the signal
    // (its poll interval, at most 1 s, as the fallback).
    try {
      ::close(results[0]);
      const std::string owner = "scale-notify:" + std::to_string(::getpid());
      PgIndex index(settings);
      PgJobSignal signal(settings);
      writeAll(ready[1], "r");
      long claimed = 0;
      while (claimed < samples) {
        if (auto job = index.claimRenderJob(owner, systemNow(), std::chrono::minutes(5))) {
          const std::int64_t t = wallMicros();
          writeAll(results[1], std::to_string(job->id) + " " + std::to_string(t) + "\n");
          index.finishRenderJob(job->id, owner, systemNow());
          ++claimed;
          continue;
        }
        signal.wait(std::chrono::milliseconds(1000));
      }
      std::_Exit(0);
    } catch (const std::exception& e) {
      std::cerr << "pg-notify host: " << e.what() << "\n";
      std::_Exit(1);
    }
  }
  ::close(ready[1]);
  ::close(results[1]);
  readByte(ready[0]);
  PgIndex index(settings);
  std::mt19937 random(22);
  std::map<RowId, std::int64_t> created;
  for (long i = 0; i < samples; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20 + random() % 100));
    const std::int64_t t0 = wallMicros();
    const RowId job = index.addRenderJob(codes[static_cast<std::size_t>(i)], "bench.render.xml", systemNow());
    created[job] = t0;
  }
  const std::string report = readAll(results[0]);
  if (waitChildren({host}) != 0) throw std::runtime_error("the pg-notify host failed (its message is above)");
  std::vector<double> delays;
  std::size_t pos = 0;
  while (pos < report.size()) {
    const std::size_t eol = report.find('\n', pos);
    const std::string line = report.substr(pos, eol - pos);
    pos = eol == std::string::npos ? report.size() : eol + 1;
    const std::size_t sp = line.find(' ');
    if (sp == std::string::npos) continue;
    const RowId job = std::stoll(line.substr(0, sp));
    const auto it = created.find(job);
    if (it == created.end()) throw std::runtime_error("the host claimed job " + std::to_string(job) + ", not one of ours");
    delays.push_back(static_cast<double>(std::stoll(line.substr(sp + 1)) - it->second) / 1e3);
  }
  if (static_cast<long>(delays.size()) != samples)
    throw std::runtime_error("the host claimed " + std::to_string(delays.size()) + " of " + std::to_string(samples) + " jobs");
  std::printf("pg-notify: %ld jobs created 20-120 ms apart; creation to claim by a listening host: median %.2f ms, "
              "p90 %.2f ms, worst %.2f ms\n",
              samples, percentile(delays, 50), percentile(delays, 90), *std::max_element(delays.begin(), delays.end()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 3) usage("usage: divitor-scale fill-sqlite INDEX ... | pg-claims CONNECTION ... | pg-notify CONNECTION ...");
    const std::string command = argv[1];
    const auto o = options(argc, argv, 3);
    if (command == "fill-sqlite") return fillSqlite(argv[2], o);
    if (command == "sqlite-arrivals") return sqliteArrivals(argv[2], o);
    if (command == "sqlite-queries") return sqliteQueries(argv[2], o);
    if (command == "pg-claims") return pgClaims(argv[2], o);
    if (command == "pg-notify") return pgNotify(argv[2], o);
    usage("unknown command '" + command + "'");
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
