<scene version="3.0.0">
    <sensor type="perspective"/>
    <shape type="ply">
        <string name="filename" value="bad_index.ply"/>
    </shape>
</scene>
