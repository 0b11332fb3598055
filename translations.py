# SPDX-License-Identifier: GPL-3.0-or-later
"""The interface in Portuguese (Brazil), the paper's language: Blender translates the labels,
tooltips' names, panel and operator titles, reports and messages through ``bpy.app.translations``
once the language is set in Preferences > Interface > Translation."""

import bpy

_LABELS = {
    # Panels and their buttons
    "Bake": "Assar", "Bake All": "Assar tudo", "Bake Presets": "Predefinições de assado",
    "Lights and Shadows": "Luzes e sombras", "World": "Mundo", "Output": "Saída", "Method": "Método",
    "Compare": "Comparar", "View": "Ver", "Lambert Bake": "Lambert Bake",
    "{count} mesh(es) selected": "{count} malha(s) selecionada(s)",
    "Options: 3D Viewport > Sidebar > Lambert Bake": "Opções: Viewport 3D > Barra lateral > Lambert Bake",
    "The paper's methods:": "Os métodos do artigo:", "Solo:": "Sozinho:", "Solo: run Compare first":
        "Sozinho: rode Comparar antes", "Open Output Folder": "Abrir pasta de saída",
    "Live Relighting": "Reiluminação ao vivo", "Stop Live Relighting": "Parar a reiluminação ao vivo",
    "Byte colors are sRGB and clamped to 0..1": "Cores em byte são sRGB e limitadas a 0..1",
    # The bake options (engine/options.py)
    "Bake Type": "Tipo de assado", "Table Size": "Tamanho da tabela", "Rounding": "Arredondamento",
    "Domain": "Domínio", "Color Type": "Tipo de cor", "Attribute": "Atributo", "Blend": "Mistura",
    "Channel": "Canal", "Normalize": "Normalizar", "Topology Modifiers": "Modificadores de topologia",
    "Intensity": "Intensidade", "Ambient": "Ambiente", "Shadows": "Sombras", "Shadow Samples": "Amostras de sombra",
    "World Samples": "Amostras do mundo", "Adaptive Sampling": "Amostragem adaptativa",
    "AO Distance": "Distância da OA", "Threads": "Threads", "Bounced Light": "Luz rebatida", "Bounces": "Rebatidas",
    "Overwrite": "Sobrescrever",
    # Their choices (R, G, B, A and RGB stay as they are)
    "Lighting": "Iluminação", "Ambient Occlusion": "Oclusão ambiente", "Vertex": "Vértice",
    "Face Corner": "Canto de face", "Float": "Float", "Byte": "Byte", "Replace": "Substituir",
    "Multiply": "Multiplicar", "Add": "Somar", "Bake Before Them": "Assar antes deles", "Refuse": "Recusar",
    "Truncate": "Truncar", "Nearest": "Mais próximo", "Reference": "Referência",
    "Square-Root Table": "Tabela de raízes quadradas", "Integrated Normalization": "Normalização integrada",
    "Fast Inverse Square Root": "Raiz quadrada inversa rápida",
    "R": "R", "G": "G", "B": "B", "A": "A", "RGB": "RGB",
}
_OPERATORS = {
    "Bake Lambert Lighting": "Assar iluminação de Lambert",
    "Bake Lambert Lighting (All Meshes)": "Assar iluminação de Lambert (todas as malhas)",
    "Compare Methods": "Comparar métodos", "Add Method": "Adicionar método", "Remove Method": "Remover método",
    "Move Method Up": "Subir método", "Move Method Down": "Descer método",
    "Add Bake Preset": "Adicionar predefinição",
    "Side by Side": "Lado a lado", "Remove Side by Side": "Remover lado a lado", "Solo": "Sozinho",
    "Live Relighting": "Reiluminação ao vivo",
}
_REPORTS = {"Cancelled: nothing was changed": "Cancelado: nada foi alterado", "Esc to cancel": "Esc para cancelar",
            "Live relighting stopped": "Reiluminação ao vivo parada",
            # Why an operator cannot run now (its poll message)
            "Make a mesh the active object": "Torne uma malha o objeto ativo",
            "A side-by-side layout is already shown: remove it first":
                "Uma disposição lado a lado já está à mostra: remova-a antes",
            "No side-by-side layout to remove": "Nenhuma disposição lado a lado para remover",
            "The method list is already empty": "A lista de métodos já está vazia"}
# The engine's and the operators' messages (their templates: see engine/errors.py), filled
# after translation; a field in braces stays as it is.
_MESSAGES = {
    # Bad input (engine and kernels): what the bake or the comparison refuses
    "No mesh selected{skipped}: select the mesh objects to bake":
        "Nenhuma malha selecionada{skipped}: selecione os objetos de malha a assar",
    "No meshes to bake in the view layer '{layer}'{skipped}":
        "Nenhuma malha a assar na camada de visualização '{layer}'{skipped}",
    "Object '{name}' is not in the view layer '{layer}' of the scene '{scene}' (its collection is excluded, or it is "
    "in another scene): a bake lights what a render of that view layer shows":
        "O objeto '{name}' não está na camada de visualização '{layer}' da cena '{scene}' (sua coleção está "
        "excluída, ou ele está em outra cena): um assado ilumina o que uma renderização dessa camada de visualização "
        "mostra",
    "Object '{name}' is in Edit Mode (a file saved in Edit Mode opens in it): switch it to Object Mode to bake it":
        "O objeto '{name}' está no Modo de edição (um arquivo salvo no Modo de edição abre nele): mude-o para o Modo "
        "de objeto para assá-lo",
    "Object '{name}' is in Sculpt Mode with Dynamic Topology (a file saved so opens in it): switch it to Object Mode "
    "to bake it":
        "O objeto '{name}' está no Modo de escultura com Topologia dinâmica (um arquivo salvo assim abre nele): "
        "mude-o para o Modo de objeto para assá-lo",
    "No lights{why}: add a light that is enabled for renders, in a collection enabled for renders and not excluded "
    "from the view layer, or give the scene a world (with the World option on)":
        "Nenhuma luz{why}: adicione uma luz habilitada para renderizações, numa coleção habilitada para "
        "renderizações e não excluída da camada de visualização, ou dê um mundo à cena (com a opção Mundo ligada)",
    "Object '{name}': its vertices or transform are not finite":
        "Objeto '{name}': seus vértices ou sua transformação não são finitos",
    "Object '{name}': its vertices reach {reach:.3g} in world space, beyond {limit:g}":
        "Objeto '{name}': seus vértices chegam a {reach:.3g} no espaço do mundo, além de {limit:g}",
    "Object '{name}': {problem}": "Objeto '{name}': {problem}",
    "Object '{name}': its modifiers change the topology ({before:,} vertices before, {after:,} after: {named}), so "
    "the colors cannot be stored on its mesh; apply or disable those modifiers, or bake before them":
        "Objeto '{name}': seus modificadores mudam a topologia ({before:,} vértices antes, {after:,} depois: "
        "{named}), então as cores não podem ser guardadas na sua malha; aplique ou desabilite esses modificadores, "
        "ou asse antes deles",
    "Method {number} of the list ({label}): {problem}": "Método {number} da lista ({label}): {problem}",
    "The method list is empty: add at least one method to compare":
        "A lista de métodos está vazia: adicione ao menos um método para comparar",
    "The selected meshes have no vertices to compare": "As malhas selecionadas não têm vértices para comparar",
    "Mesh '{mesh}' has an attribute '{name}' that is not a color attribute: Compare writes its methods there; rename "
    "it":
        "A malha '{mesh}' tem um atributo '{name}' que não é um atributo de cor: Comparar grava seus métodos ali; "
        "renomeie-o",
    "Threads must be 0 (every core) or more, not {threads}":
        "Threads deve ser 0 (todos os núcleos) ou mais, não {threads}",
    "The AO distance must be 0 (the world's) or a positive distance up to {limit:g}, not {distance}":
        "A distância da OA deve ser 0 (a do mundo) ou uma distância positiva até {limit:g}, não {distance}",
    "The bake's {label} is not finite": "A {label} do assado não é finita",
    "The bake's {label} is beyond {limit:g}": "A {label} do assado passa de {limit:g}",
    "intensity": "intensidade",
    "ambient colour": "cor ambiente",
    "{label} must be from 1 to {most:,}, not {samples}": "{label} devem ser de 1 a {most:,}, não {samples}",
    "Shadow samples": "Amostras de sombra",
    "World samples": "Amostras do mundo",
    "{label} must be one of {choices}, not {value!r}": "{label} deve ser um de {choices}, não {value!r}",
    "The attribute name is empty": "O nome do atributo está vazio",
    "Attribute name '{name}' starts with '.', which Blender keeps for internal data":
        "O nome de atributo '{name}' começa com '.', que o Blender reserva para dados internos",
    "Attribute name '{name}' is a vertex group's on object '{object}': choose another name":
        "O nome de atributo '{name}' é de um grupo de vértices do objeto '{object}': escolha outro nome",
    "Attribute name '{name}' is Blender's own ({use}) on mesh '{mesh}': choose another name":
        "O nome de atributo '{name}' é do próprio Blender ({use}) na malha '{mesh}': escolha outro nome",
    "a UV map": "um mapa UV",
    "material indices": "índices de material",
    "flat shading": "sombreamento plano",
    "sharp edges": "arestas vivas",
    "vertex creases": "vincos de vértices",
    "edge creases": "vincos de arestas",
    "vertex bevel weights": "pesos de chanfro dos vértices",
    "edge bevel weights": "pesos de chanfro das arestas",
    "custom normals": "normais personalizadas",
    "Mesh '{mesh}' already has {kind} '{name}' ({type} on {domain}), not {color_type} on {target_domain}: choose "
    "another name{or_overwrite}":
        "A malha '{mesh}' já tem {kind} '{name}' ({type} em {domain}), não {color_type} em {target_domain}: escolha "
        "outro nome{or_overwrite}",
    "a color attribute": "um atributo de cor",
    "an attribute": "um atributo",
    ", or enable Overwrite": ", ou habilite Sobrescrever",
    "Attribute name '{name}' is taken on mesh '{mesh}' by data that is not a color attribute: choose another name":
        "O nome de atributo '{name}' está ocupado na malha '{mesh}' por dados que não são um atributo de cor: "
        "escolha outro nome",
    "View layer '{name}' could not be read as a render reads it":
        "A camada de visualização '{name}' não pôde ser lida como uma renderização a lê",
    "A render is running: bake once it has finished": "Há uma renderização em andamento: asse quando ela terminar",
    "World '{name}': its colour times strength is not finite or is beyond {limit:g}":
        "Mundo '{name}': sua cor vezes a força não é finita ou passa de {limit:g}",
    "World '{name}' ({reason}) is read through a Cycles render: enable the Cycles add-on":
        "O mundo '{name}' ({reason}) é lido por uma renderização do Cycles: habilite o add-on Cycles",
    "its Surface is a {node} node": "sua Superfície é um nó {node}",
    "Bounces must be from 0 to {most}, not {bounces}": "As rebatidas vão de 0 a {most}, não {bounces}",
    "Light '{name}': its light linking is not applied to the light that bounces":
        "Luz '{name}': sua vinculação de luz não se aplica à luz que rebate",
    "Material '{name}': {reason}, so bounced light takes its Viewport Display colour":
        "Material '{name}': {reason}, então a luz rebatida toma sua cor de Exibição na viewport",
    "it has no Material Output": "ele não tem Saída de material",
    "its {node} node has no image, or is not a flat repeated one":
        "seu nó {node} não tem imagem, ou não é plano e repetido",
    "its {node} node's vector comes from a {source} node": "o vetor do seu nó {node} vem de um nó {source}",
    "the {socket} of its {node} node comes from a {source} node": "o {socket} do seu nó {node} vem de um nó {source}",
    "it has no World Output": "ele não tem Saída de mundo",
    "its {socket} link or node is muted or invalid": "sua ligação ou nó de {socket} está silenciado ou inválido",
    "the {socket} of its {node} node comes from another node": "o {socket} do seu nó {node} vem de outro nó",
    "its Background colour comes from a {node} node": "a cor do seu Fundo vem de um nó {node}",
    "its Environment Texture's vector comes from a {node} node":
        "o vetor da sua Textura de ambiente vem de um nó {node}",
    "its {node} node moves, stretches or flattens directions": "seu nó {node} move, estica ou achata as direções",
    "its texture coordinates are {node}'s {socket}": "suas coordenadas de textura são {socket} de {node}",
    "its image '{image}' is a {source}": "sua imagem '{image}' é {source}",
    "its image '{image}' is in {colorspace}": "sua imagem '{image}' está em {colorspace}",
    "its image '{image}' has transparent pixels": "sua imagem '{image}' tem pixels transparentes",
    "The world could not be rendered into {folder}: see Blender's messages (is the disk full?)":
        "O mundo não pôde ser renderizado em {folder}: veja as mensagens do Blender (o disco está cheio?)",
    "Comparing needs OpenImageIO, which this Blender does not bundle (the bpy module exposes it from 4.4 on)":
        "Comparar precisa do OpenImageIO, que este Blender não inclui (o módulo bpy o expõe a partir do 4.4)",
    "Could not read {path}: {why}": "Não foi possível ler {path}: {why}",
    "Could not write {path}: {why}": "Não foi possível gravar {path}: {why}",
    "Could not write {name} in {folder}: {why}": "Não foi possível gravar {name} em {folder}: {why}",
    "Could not write {name}: no space left on the device of {folder}":
        "Não foi possível gravar {name}: não há espaço no dispositivo de {folder}",
    "no space left on its device ({free:,} bytes free)": "não há espaço no seu dispositivo ({free:,} bytes livres)",
    "nothing was written (see Blender's messages)": "nada foi gravado (veja as mensagens do Blender)",
    "Choose an output folder (a relative '//' folder needs a saved file)":
        "Escolha uma pasta de saída (uma pasta relativa '//' precisa de um arquivo salvo)",
    "Cannot write to the output folder {folder}: {why}": "Não é possível gravar na pasta de saída {folder}: {why}",
    "Cannot find a new folder name in {folder}": "Não foi possível achar um novo nome de pasta em {folder}",
    # The kernels' (a light's values, the methods and their tables)
    "Light {light!r}: unknown type {kind!r}": "Luz {light!r}: tipo desconhecido {kind!r}",
    "Light {light!r}: its {label} is not finite": "Luz {light!r}: há um valor não finito em {label}",
    "Light {light!r}: its {label} is beyond {limit:g}": "Luz {light!r}: há um valor além de {limit:g} em {label}",
    "colour and power": "cor e potência",
    "rotation and scale": "rotação e escala",
    "spot size": "tamanho do holofote",
    "spot blend": "mistura do holofote",
    "radius": "raio",
    "angle": "ângulo",
    "size": "tamanho",
    "spread": "abertura",
    "location": "localização",
    "Light {light!r}: rgb and position need 3 values, axes 3 x 3":
        "Luz {light!r}: rgb e posição precisam de 3 valores, os eixos de 3 x 3",
    "Light {light!r}: its power over this distance exceeds the largest float32 colour":
        "Luz {light!r}: sua potência nesta distância excede a maior cor em float32",
    "Light {light!r}: it is closer to a vertex than float32 can measure (about 1e-19 of the baked meshes' size), but "
    "not on it":
        "Luz {light!r}: ela está mais perto de um vértice do que float32 pode medir (cerca de 1e-19 do tamanho das "
        "malhas assadas), mas não sobre ele",
    "Light {light!r}: its light here exceeds the largest float32 colour (3.4e+38)":
        "Luz {light!r}: sua luz aqui excede a maior cor em float32 (3.4e+38)",
    "Light {light!r}: together they exceed the largest float32 colour (3.4e+38)":
        "Luz {light!r}: juntas, elas excedem a maior cor em float32 (3.4e+38)",
    "Bad method spec {entry!r}: write METHOD[:TABLE_SIZE[:ROUNDING]]":
        "Especificação de método inválida {entry!r}: escreva MÉTODO[:TAMANHO_DA_TABELA[:ARREDONDAMENTO]]",
    "Bad method spec {entry!r}: {method} has no table":
        "Especificação de método inválida {entry!r}: {method} não tem tabela",
    "Bad method spec {entry!r}: the table size must be an integer":
        "Especificação de método inválida {entry!r}: o tamanho da tabela deve ser um inteiro",
    "Unknown method {method!r}: choose one of {choices}": "Método desconhecido {method!r}: escolha um de {choices}",
    "Table size must be an integer, not {size!r}": "O tamanho da tabela deve ser um inteiro, não {size!r}",
    "Table size {size} is out of range: it must be from {low:,} to {high:,}":
        "O tamanho da tabela {size} está fora do intervalo: deve ser de {low:,} a {high:,}",
    "Rounding must be one of {choices}, not {rounding!r}":
        "O arredondamento deve ser um de {choices}, não {rounding!r}",
    # Warnings: what the bake skips or reads otherwise than a render would
    "Skipped '{name}': it is {kind}, not a mesh": "Ignorado '{name}': é {kind}, não uma malha",
    "a camera": "uma câmera",
    "a light": "uma luz",
    "an empty": "um vazio",
    "a curve": "uma curva",
    "a surface": "uma superfície",
    "a font": "um texto",
    "a meta": "uma metaesfera",
    "a curves": "um objeto de curvas",
    "a pointcloud": "uma nuvem de pontos",
    "a volume": "um volume",
    "a greasepencil": "um Grease Pencil", "a gpencil": "um Grease Pencil",
    "an armature": "uma armação",
    "a lattice": "uma treliça",
    "a light probe": "uma sonda de luz",
    "a speaker": "um alto-falante",
    "Skipped '{name}': its mesh '{mesh}' is linked from a library or otherwise not editable; make it local to bake it":
        "Ignorado '{name}': sua malha '{mesh}' está vinculada de uma biblioteca ou não é editável; torne-a local "
        "para assá-la",
    "Skipped '{name}': it shares its mesh with '{owner}', which was baked":
        "Ignorado '{name}': ele compartilha sua malha com '{owner}', que foi assado",
    "{before} ({message})": "{before} ({message})",
    "World '{name}' gives no light and there are no lights: the bake is black":
        "O mundo '{name}' não dá luz e não há luzes: o assado fica preto",
    "World '{name}': its Diffuse ray visibility is off, so it gives no light, as in Cycles":
        "Mundo '{name}': sua visibilidade de raios difusos está desligada, então ele não dá luz, como no Cycles",
    "World '{name}': its Light Path node is read as a camera ray sees it, not as the rays that light a bake do":
        "Mundo '{name}': seu nó Caminho de luz é lido como um raio da câmera o vê, não como os raios que iluminam um "
        "assado",
    "Byte colors stop at 1: {share:.1%} of the elements were brighter and are clamped; turn on Normalize, or lower "
    "the Intensity":
        "Cores em byte param em 1: {share:.1%} dos elementos eram mais claros e foram limitados; ligue Normalizar, "
        "ou diminua a Intensidade",
    "Object '{name}' is disabled for renders: it is baked without its modifiers, and casts no shadow":
        "O objeto '{name}' está desabilitado para renderizações: é assado sem seus modificadores e não projeta sombra",
    "Object '{name}': {named} change the topology, so its mesh is baked as it is before its modifiers: Mirror and "
    "Array show the colors of the part that exists on every copy, Subdivision those of its cage; shadows still come "
    "from the evaluated mesh":
        "Objeto '{name}': {named} mudam a topologia, então sua malha é assada como é antes dos modificadores: "
        "Espelhar e Matriz mostram as cores da parte que existe em cada cópia, Subdivisão as da sua gaiola; as "
        "sombras ainda vêm da malha avaliada",
    "its modifiers": "seus modificadores",
    "Object '{name}': {what} in Lambert Bake": "Objeto '{name}': {what} no Lambert Bake",
    "its hair curves cast no shadow": "suas curvas de cabelo não projetam sombra",
    "its volume casts no shadow": "seu volume não projeta sombra",
    "its hair particles cast no shadow": "suas partículas de cabelo não projetam sombra",
    "its adaptive subdivision, which Cycles dices at render time, casts at its Subdivision's render level":
        "sua subdivisão adaptativa, que o Cycles fatia ao renderizar, projeta sombra no nível de renderização da sua "
        "Subdivisão",
    "Object '{name}': {count:,} of its triangles have a corner that is not finite or lies beyond {limit:g}, and cast "
    "no shadow":
        "Objeto '{name}': {count:,} dos seus triângulos têm um canto que não é finito ou fica além de {limit:g}, e "
        "não projetam sombra",
    "{light} (instanced by {instancer})": "{light} (instanciada por {instancer})",
    "Light '{name}': its Diffuse ray visibility is off, so it gives no light, as in Cycles":
        "Luz '{name}': sua visibilidade de raios difusos está desligada, então ela não dá luz, como no Cycles",
    "Light '{name}' gives no light in a render: it is disabled for renders, or in a collection disabled for renders "
    "or excluded from the view layer":
        "A luz '{name}' não dá luz numa renderização: está desabilitada para renderizações, ou numa coleção "
        "desabilitada para renderizações ou excluída da camada de visualização",
    "Light '{name}': {why}, so it gives no light, as in Cycles":
        "Luz '{name}': {why}, então ela não dá luz, como no Cycles",
    "its scale leaves it no direction": "sua escala não lhe deixa direção",
    "its scale flattens its cone": "sua escala achata seu cone",
    "its scale leaves it no area": "sua escala não lhe deixa área",
    "Light '{name}': its {node} node is not read by Lambert Bake, which bakes the light without its nodes; use an "
    "Emission node with a constant Color and Strength":
        "Luz '{name}': seu nó {node} não é lido pelo Lambert Bake, que assa a luz sem seus nós; use um nó Emissão "
        "com Cor e Força constantes",
    # The bake's summary
    "Baked {count:,} {unit} on {objects} object(s)": "Assados {count:,} {unit} em {objects} objeto(s)",
    "vertices": "vértices",
    "face corners": "cantos de face",
    "{baked} with ambient occlusion ({rays} rays) in {time}": "{baked} com oclusão ambiente ({rays} raios) em {time}",
    "{baked} from {lights} light(s){world} with {method} in {time}":
        "{baked} a partir de {lights} luz(es){world} com {method} em {time}",
    " and the world '{name}'": " e do mundo '{name}'",
    "{world}, {bounces} bounce(s)": "{world}, {bounces} rebatida(s)",
    "{method} ({entries:,} entries, {rounding})": "{method} ({entries:,} entradas, {rounding})",
    "{milliseconds:.1f} ms{normalized}": "{milliseconds:.1f} ms{normalized}",
    ", normalized by {factor:.4g}": ", normalizado por {factor:.4g}",
    # Live relighting
    "Live relighting stopped: the window shows the scene '{scene}', not '{relit}', which it relights":
        "Reiluminação ao vivo parada: a janela mostra a cena '{scene}', não '{relit}', que ela reilumina",
    "Live relighting stopped: '{name}' was deleted": "Reiluminação ao vivo parada: '{name}' foi apagado",
    "Live relighting stopped: '{name}' left the scene '{scene}'":
        "Reiluminação ao vivo parada: '{name}' saiu da cena '{scene}'",
    "Live relighting paused: '{name}' is in Edit Mode": "Reiluminação ao vivo pausada: '{name}' está no Modo de edição",
    "Live relighting of {count} object(s)": "Reiluminação ao vivo de {count} objeto(s)",
    # The operators' own, and why one cannot run now
    "Compared {methods} methods on {elements:,} elements: wrote {folder}":
        "{methods} métodos comparados em {elements:,} elementos: gravado em {folder}",
    "Laid out {count} methods beside '{name}'": "{count} métodos dispostos ao lado de '{name}'",
    "The active object has no color attribute '{name}'": "O objeto ativo não tem o atributo de cor '{name}'",
    "Switch to Object Mode to {action}": "Mude para o Modo de objeto para {action}",
    "Switch to Object or Vertex Paint Mode to {action}":
        "Mude para o Modo de objeto ou Pintura de vértices para {action}",
    "run": "executar",
    "bake": "assar",
    "compare": "comparar",
    "relight live": "reiluminar ao vivo",
    "lay out the methods": "dispor os métodos",
    "solo a method": "mostrar um método sozinho",
    "'{name}' has no compared attributes: run Compare first":
        "'{name}' não tem atributos comparados: rode Comparar antes",
    "The selected method is already at the top": "O método selecionado já está no topo",
    "The selected method is already at the bottom": "O método selecionado já está no fim",
}

TRANSLATIONS = {"pt_BR": {**{("*", text): pt for text, pt in {**_LABELS, **_REPORTS, **_MESSAGES}.items()},
                          **{("Operator", text): pt for text, pt in _OPERATORS.items()}}}


def register():
    unregister()   # registering twice must not fail
    bpy.app.translations.register(__package__, TRANSLATIONS)


def unregister():
    try:
        bpy.app.translations.unregister(__package__)
    except (ValueError, RuntimeError):
        pass   # not registered
