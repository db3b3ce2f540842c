<scene version="3.0.0">
    <sensor type="perspective"/>
    <shape type="cube">
        <transform name="to_world">
            <translate x="NaN" y="0" z="0"/>
        </transform>
    </shape>
</scene>
