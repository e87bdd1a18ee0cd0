3<divitor-response version="1">
  <exams total="1" offset="0" limit="20">
    <exam code="E2026-0042" state="finished" clinic="clinic-a" patient-id="P-17" patient-name="Dupont^Anne" study-date="20261201" study-uid="1.2.3.4" accession="ACC42" created="2026-12-01T08:12:03.000Z" updated="2026-12-02T03:40:11.511Z">
      <receipt clinic="clinic-a" patient-id="P-17" patient-name="Dupont^Anne" received-date="20261130" due-date="20261215" notes="cracked base" registered="2026-11-30T15:02:00.000Z"/>
      <field name="colour" value="blue"/>
    </exam>
  </exams>
</divitor-response>
