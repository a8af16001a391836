<?xml version="1.0"?>
<package format="2">
  <name>drake_prosthesis</name>
  <version>0.1.0</version>
  <description>Models of the drake_prosthesis toolkit: the KIT Prosthetic Hand (female and male
  sizes), the objects of the thesis' studies and a table.</description>
  <maintainer email="maintainers@drake-prosthesis.invalid">drake_prosthesis maintainers</maintainer>
  <license>BSD-3-Clause</license>
</package>
