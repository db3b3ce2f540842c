<scene version="3.0.0">
    <sensor type="perspective"/>
    <shape type="sphere">
        <float name="radius" value="-0.5"/>
    </shape>
</scene>
