<scene version="3.0.0">
    <sensor type="perspective"/>
    <shape type="cube">
        <ref id="missing_material"/>
    </shape>
</scene>
