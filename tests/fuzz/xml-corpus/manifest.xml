4<exam-manifest version="1" exam="E1">
<measurement name="overjet" value="3.1" unit="mm"/>
<file name="maxillary.stl" size="5" sha256="aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"/>
<file name="teeth/16.stl" size="5" sha256="aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"/>
</exam-manifest>
