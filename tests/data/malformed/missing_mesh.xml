<scene version="3.0.0">
    <sensor type="perspective"/>
    <shape type="obj">
        <string name="filename" value="does_not_exist.obj"/>
    </shape>
</scene>
