3<divitor-response version="1">
  <error code="not-found" message="no exam E2026-0077"/>
</divitor-response>
