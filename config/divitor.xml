<?xml version="1.0" encoding="UTF-8"?>
<!-- DIVITOR configuration, shared by divitor-scp and divitor-renderd (schema: divitor.xsd).
     Every key is shown with its default. Unknown elements or attributes are an error.
     Relative paths are relative to the folder of this file.
     Durations: 500ms, 30s, 90m, 1h, 2d (a bare number is seconds).
     Sizes: 65536, 64KiB, 512MiB, 4GiB (a bare number is bytes). -->
<divitor>
  <!-- root: the archive folder (incoming/, dicom/, exams/, spool/pending/, index.sqlite).
       sync: normal (SQLite commits survive a process crash; the DICOM files are always
       fsynced and the index is reconciled with them at start) or full (fsync every commit);
       min-free: the disk floor: below it new C-STOREs get A700 and renderd starts no job
       (0: none); index: sqlite (index.sqlite in the root) or postgresql, then connection (a
       libpq connection string, e.g. postgresql:///divitor?host=/run/postgresql) and optionally
       password-file (its first line; else PGPASSWORD or ~/.pgpass) - docs/postgresql.md. -->
  <archive root="archive" sync="normal" min-free="1GiB" index="sqlite"/>

  <!-- The DICOM Storage SCP.
       aet: our AE title (called AE checked); bind/port: numeric listen address;
       max-associations: at once, beyond that a transient rejection;
       stable-seconds: a series is complete when nothing arrived for this long;
       duplicate-policy: same SOP Instance UID with other content: reject | keep-newer;
       network-timeout: ACSE/DIMSE timeout; stop-timeout: bound for in-flight associations
       at SIGTERM; max-pdu: largest PDU we receive (4096..131072);
       max-dataset-depth / max-dataset-elements / max-element-length: a received dataset's
       sequence nesting, element count and longest value, checked before it is parsed
       (beyond: the C-STORE is refused with C000); max-inflated-size: the same for the size
       a deflated dataset inflates to;
       artim-timeout: a connection's time to send its A-ASSOCIATE-RQ; idle-timeout: an
       association's wait for its next command (then aborted); max-connections-per-host:
       connections from one address at once (beyond: a transient rejection);
       tls-port + tls-cert + tls-key (PEM): DICOM TLS on its own port as well, e.g.
       tls-port="2762" tls-cert="tls/cert.pem" tls-key="tls/key.pem"; tls-ca: also require a
       client certificate signed by this CA. -->
  <scp aet="DIVITOR" bind="127.0.0.1" port="11112" max-associations="16" stable-seconds="30"
       duplicate-policy="reject" network-timeout="30s" stop-timeout="10s" max-pdu="116794"
       max-dataset-depth="64" max-dataset-elements="500000" max-element-length="1GiB"
       max-inflated-size="256MiB" artim-timeout="10s" idle-timeout="30s" max-connections-per-host="8">
    <!-- <allow calling-aet="CT01" host="192.0.2.10"/>: an association must match one entry
         (every attribute given); with no entry any calling AE from any host is accepted. -->
    <!-- <trusted-resender calling-aet="PACS1"/>: a sender whose series may join an exam of
         another study (re-sends); anyone else's such series is stored, reported as an
         exam conflict and left out of the exam and its render batch. -->
    <!-- The storage SOP classes accepted (this list is the default). -->
    <sop-classes>
      <sop-class uid="1.2.840.10008.5.1.4.1.1.2"/>      <!-- CT Image Storage -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.2.1"/>    <!-- Enhanced CT Image Storage -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.2.2"/>    <!-- Legacy Converted Enhanced CT -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.7"/>      <!-- Secondary Capture -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.7.2"/>    <!-- Multi-frame Grayscale Byte SC -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.7.3"/>    <!-- Multi-frame Grayscale Word SC -->
      <sop-class uid="1.2.840.10008.5.1.4.1.11.1"/>     <!-- Grayscale Softcopy Presentation State -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.88.67"/>  <!-- X-Ray Radiation Dose SR -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.104.1"/>  <!-- Encapsulated PDF -->
      <sop-class uid="1.2.840.10008.5.1.4.1.1.66"/>     <!-- Raw Data -->
    </sop-classes>
  </scp>

  <!-- Which arch a series shows, from SeriesDescription / ProtocolName / BodyPartExamined.
       Rules are tried in order, the first match wins; giving <arch-rules> replaces this list.
       field: any | series-description | protocol-name | body-part;
       contains: case-insensitive substring, or regex: ECMAScript, case-insensitive, searched;
       arch: maxillary | mandible | both. -->
  <arch-rules>
    <rule field="any" regex="maxill.*mandib|mandib.*maxill" arch="both"/>
    <rule field="any" contains="both" arch="both"/>
    <rule field="any" contains="jaws" arch="both"/>
    <rule field="any" contains="maxill" arch="maxillary"/>
    <rule field="any" contains="upper" arch="maxillary"/>
    <rule field="any" contains="superior" arch="maxillary"/>
    <rule field="any" regex="\bmax\b" arch="maxillary"/>
    <rule field="any" contains="mandib" arch="mandible"/>
    <rule field="any" contains="lower" arch="mandible"/>
    <rule field="any" contains="inferior" arch="mandible"/>
  </arch-rules>

  <!-- The HTTP(S) XML query endpoint of divitor-scp.
       enabled: false turns it off; tls-cert + tls-key (PEM files, both or neither) turn on HTTPS,
       e.g. tls-cert="tls/cert.pem" tls-key="tls/key.pem";
       threads: I/O threads; max-body, max-headers, max-header-bytes, request-timeout: limits
       against hostile clients; max-connections: at once (beyond: 503); max-connections-per-host:
       from one address (beyond: 503); max-pending-headers: connections still sending their
       request header (beyond: 503); page-size: default page of a query,
       max-page-size: the largest a client may ask for; web="PATH" (the web target's
       BUILD/web/site, docs/viewer.md) also serves the clinic's viewer at / (absent: no viewer);
       allow-plain-http: a non-loopback bind without TLS is refused unless true (behind a
       TLS-terminating proxy). GET /health (no key) and GET /metrics (a lab key) are answered
       here too. -->
  <query enabled="true" bind="127.0.0.1" port="8080" threads="2" max-body="1MiB" max-headers="64"
         max-header-bytes="16KiB" request-timeout="10s" max-connections="256"
         max-connections-per-host="32" max-pending-headers="64" page-size="100"
         max-page-size="1000" allow-plain-http="false"/>

  <!-- The render daemon.
       workers: worker processes at once (auto: the number of cores);
       threads-per-worker: threads of each job's parallel stages (auto: cores / workers);
       window: when jobs may start, local time: always, or HH:MM-HH:MM[,...] (e.g. 22:00-06:00);
       job-timeout, memory-limit: per worker; retries: after the first attempt, the first retry
       waits retry-backoff, each further one twice as long; lease: how long a claimed job stays
       ours without renewal (renewed while it runs); poll: how often the spool and index are scanned;
       surface-cache: how long an exam's arch surfaces and teeth are kept (archive cache/surfaces) so a
       re-render after a correction reuses the ones whose inputs did not change (0s: off);
       stop-timeout: at SIGTERM, how long running jobs may finish and publish before the rest
       are stopped and re-queued (under the unit's TimeoutStopSec=30). -->
  <renderd workers="auto" threads-per-worker="auto" window="always" job-timeout="1h" retries="2" retry-backoff="60s"
           memory-limit="4GiB" lease="60s" poll="5s" surface-cache="30d" stop-timeout="20s"/>

  <!-- level: trace | debug | info | warn | error | critical | off (patient names never at info);
       file: also log to this file (e.g. file="log/{program}.log": {program} is the daemon's
       name, so the two daemons do not share one file); absent: console only;
       max-file-size / max-files: the file rotates beyond this size, this many files kept.
       SIGHUP reopens the file. -->
  <log level="info" max-file-size="64MiB" max-files="5"/>
</divitor>
