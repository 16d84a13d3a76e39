# cmake -DIN=file -DOUT=file.cpp -DSYMBOL=name -P EmbedText.cmake
# Writes a C++ source defining `const char* const SYMBOL` holding IN's text.
file(READ ${IN} content)
set(delim "gaitcoach_embed")
file(WRITE ${OUT}.tmp "// Generated from ${IN}; do not edit.\nnamespace gaitcoach::robot::embedded {\nextern const char* const ${SYMBOL};\nconst char* const ${SYMBOL} = R\"${delim}(${content})${delim}\";\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
