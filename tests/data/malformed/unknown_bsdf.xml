<scene version="3.0.0">
    <sensor type="perspective"/>
    <shape type="cube">
        <bsdf type="velvet"/>
    </shape>
</scene>
