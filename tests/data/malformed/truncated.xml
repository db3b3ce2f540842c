<scene version="3.0.0">
    <sensor type="perspective">
        <float name="fov" value="45"/>
    </sensor>
    <shape type="cube">
