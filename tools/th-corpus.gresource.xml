<?xml version="1.0" encoding="UTF-8"?>
<!-- The embedded default corpus of th-record-synthetic. -->
<gresources>
  <gresource prefix="/org/talkinghead">
    <file>corpus-en.txt</file>
  </gresource>
</gresources>
