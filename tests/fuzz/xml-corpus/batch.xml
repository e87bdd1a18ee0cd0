1<?xml version="1.0"?>
<render-batch version="1">
  <exam code="A1234" clinic="North"/>                        <!-- code: [A-Za-z0-9._-], 1..64 -->
  <series role="maxillary" series-uid="1.2.826.0.1.1" study-uid="1.2.826.0.1"
          directory="dicom/1.2.826.0.1/1.2.826.0.1.1" header="dicom/1.2.826.0.1/1.2.826.0.1.1/series.xml"
          instances="300"/>
  <series role="mandible" series-uid="1.2.826.0.1.2" study-uid="1.2.826.0.1"
          directory="dicom/1.2.826.0.1/1.2.826.0.1.2"/>
  <preprocessing brightness="0" contrast="1" smoothing="0.5">
    <rotation x="0" y="0" z="0"/>
  </preprocessing>
  <segmentation threshold="auto"/>
  <reference-marks detect="auto">
    <mark role="maxillary" slice="12" column="100.5" row="200"/>
  </reference-marks>
  <tooth-grid>
    <key-image role="maxillary" slice="40">
      <cell fdi="11" column="200" row="100" width="30" height="40"/>
    </key-image>
  </tooth-grid>
  <outputs>
    <output name="arch-stl"/>
    <output name="measurements"/>
  </outputs>
</render-batch>
