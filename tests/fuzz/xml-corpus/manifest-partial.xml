4<exam-manifest version="1" exam="E1">
<measurement name="mesiodistal-width" arch="maxillary" tooth="16" value="10.136" unit="mm"/>
<measurement name="bolton-overall" arch="both" absent="no mandible teeth" unit="%"/>
<file name="maxillary.stl" size="5" sha256="aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"/>
<missing output="occluded-model" stage="maxillary/marks" reason="reference mark missing"/>
<missing output="arch-stl" arch="mandible" stage="mandible/surface" reason="no plaster surface"/>
</exam-manifest>
