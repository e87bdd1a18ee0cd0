0<divitor>
  <archive root="archive" sync="full"/>
  <log level="debug" file="d.log"/>
  <renderd workers="3" threads-per-worker="1" window="22:00-06:00, 12:00-13:30" job-timeout="2h" retries="0" retry-backoff="30s" memory-limit="2GiB" lease="60s" poll="5s"/>
  <scp aet="LAB" bind="127.0.0.2" port="104" max-associations="8" stable-seconds="2m" duplicate-policy="keep-newer" network-timeout="30s" stop-timeout="10s" max-pdu="16KiB">
    <allow calling-aet="CT01" host="10.0.0.5"/>
    <sop-classes><sop-class uid="1.2.840.10008.5.1.4.1.1.2"/></sop-classes>
  </scp>
  <query enabled="true" bind="::1" port="8443" tls-cert="c.pem" tls-key="k.pem" threads="2" max-body="1MiB" max-headers="64" max-header-bytes="16KiB" request-timeout="10s" max-connections="256" page-size="100" max-page-size="1000"/>
  <arch-rules><rule field="series-description" regex="^a$" arch="both"/><rule contains="upper" arch="maxillary"/></arch-rules>
</divitor>
