<scene version="3.0.0">
    <sensor type="perspective"/>
    <camera type="perspective"/>
</scene>
