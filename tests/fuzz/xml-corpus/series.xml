5<?xml version="1.0" encoding="UTF-8"?>
<series-header version="1" specific-character-set="">
  <patient id="PHANTOM-1" name="PHANTOM^PLASTER" birth-date="" sex="O" />
  <study instance-uid="2.25.74942529441014710478224351327272366005" id="1" date="20250115" time="093000" description="DIVITOR phantom plaster" accession-number="PH1" referring-physician="" />
  <series instance-uid="2.25.165729677551821303135078294077442446512" modality="CT" description="Maxillary" protocol-name="Plaster cast" body-part-examined="" date="20250115" time="093100" number="1" />
  <equipment manufacturer="DIVITOR phantom" model="analytic plaster v1" station-name="PHANTOM" software-versions="divitor phantom 1" institution-name="DIVITOR lab" />
  <management exam-code="" clinic="" received-time="" calling-ae="" arch="" />
  <geometry valid="true" size="256 256 3" spacing="0.4 0.4 0.4000000000000057" origin="-51 -51 99.6" row-axis="1 0 0" column-axis="0 1 0" slice-axis="0 0 1" gantry-tilt="0" />
  <instances>
    <instance sop-instance-uid="2.25.90538295378383034767856495234569435867" sop-class-uid="1.2.840.10008.5.1.4.1.1.2" transfer-syntax-uid="1.2.840.10008.1.2.1" file="CT0001.dcm" frame="0" instance-number="1" acquisition-date="20250115" acquisition-time="093000" content-date="20250115" content-time="093000">
      <position source="standard" value="-51 -51 99.6" />
      <orientation source="standard" value="1 0 0 0 1 0" />
      <pixel-spacing source="standard" value="0.4 0.4" />
      <slice location="99.6" thickness="0.4" />
      <pixel rows="256" columns="256" bits-allocated="16" bits-stored="12" high-bit="11" signed="false" samples-per-pixel="1" photometric="MONOCHROME2" />
      <rescale present="true" slope="1" intercept="-1024" type="HU" />
      <window center="400" width="3000" />
    </instance>
    <instance sop-instance-uid="2.25.81889351828081966748242087463869332646" sop-class-uid="1.2.840.10008.5.1.4.1.1.2" transfer-syntax-uid="1.2.840.10008.1.2.1" file="CT0002.dcm" frame="0" instance-number="2" acquisition-date="20250115" acquisition-time="093000" content-date="20250115" content-time="093000">
      <position source="standard" value="-51 -51 100" />
      <orientation source="standard" value="1 0 0 0 1 0" />
      <pixel-spacing source="standard" value="0.4 0.4" />
      <slice location="100" thickness="0.4" />
      <pixel rows="256" columns="256" bits-allocated="16" bits-stored="12" high-bit="11" signed="false" samples-per-pixel="1" photometric="MONOCHROME2" />
      <rescale present="true" slope="1" intercept="-1024" type="HU" />
      <window center="400" width="3000" />
    </instance>
    <instance sop-instance-uid="2.25.171046486425396377762215130107916125597" sop-class-uid="1.2.840.10008.5.1.4.1.1.2" transfer-syntax-uid="1.2.840.10008.1.2.1" file="CT0003.dcm" frame="0" instance-number="3" acquisition-date="20250115" acquisition-time="093000" content-date="20250115" content-time="093000">
      <position source="standard" value="-51 -51 100.4" />
      <orientation source="standard" value="1 0 0 0 1 0" />
      <pixel-spacing source="standard" value="0.4 0.4" />
      <slice location="100.4" thickness="0.4" />
      <pixel rows="256" columns="256" bits-allocated="16" bits-stored="12" high-bit="11" signed="false" samples-per-pixel="1" photometric="MONOCHROME2" />
      <rescale present="true" slope="1" intercept="-1024" type="HU" />
      <window center="400" width="3000" />
    </instance>
  </instances>
  <private-elements />
  <warnings />
</series-header>
